"""The ``thesis`` recoil model: the study's state jump and reaction force (Eq. 38, 51-58).

Position kept, attitude η' = (0, −30°, 0) in the study's frame (our pitch +30°,
nose up; yaw kept), body velocity (v_q0, 0, 0) with v_q0 from Eq. 38, ω' = 0;
then for an open-loop window the thrust is held at m_q g with equal rotors
and the reaction force F_r = m_q |ẋ'| = m_q cos30° v_q0 (Eq. 58, exact
trigonometry) pushes along body −x.  The rocket leaves at v_rel along the
launcher.  This is not momentum-conserving; it is the study's model, for
reproduction.  Eq. 38 has a real solution only above the minimum launch
velocity (54.2494 m/s at 50 m): below it the launch is refused.
"""

from __future__ import annotations

import math

from sitl.core.frames import body_to_ned, euler_from_quat, quat_from_euler
from sitl.physics.model import QuadModel, VehicleState
from sitl.physics.vehicle_params import VehicleParams
from sitl.physics.recoil.recoil_common import (
    LaunchSettings,
    RecoilForce,
    Refusal,
    Separation,
    split_bodies,
)
from sitl.physics.rocket_ballistic import RocketState
from sitl.thesis_equations import PITCH_AFTER_LAUNCH_STUDY_DEG, min_launch_velocity, v_q0_squared

NAME = "thesis"
SUMMARY = "the study's state jump (Eq. 52-53) and reaction force F_r (Eq. 58) for an open-loop window"


def check(rocket_speed_mps: float, settings: LaunchSettings, state: VehicleState,
          params: VehicleParams) -> Refusal | None:
    """Refuse velocities for which Eq. 38 has no real v_q0."""
    h0 = state.altitude_m
    m_q, m_r, g = params.quad_mass_kg, params.rocket.mass_kg, params.gravity_mps2
    if v_q0_squared(rocket_speed_mps, m_q, m_r, g, h0) >= 0.0:
        return None
    v_min = min_launch_velocity(m_q, m_r, g, h0) if m_q > m_r else float("inf")
    return Refusal("infeasible",
                   f"thesis model: {rocket_speed_mps:g} m/s is below the minimum {v_min:.4f} m/s at "
                   f"{h0:.1f} m (Eq. 38 has no real solution)", False)


def separate(state: VehicleState, rocket_speed_mps: float, settings: LaunchSettings,
             params: VehicleParams, dt_us: int) -> Separation:
    """The study's state jump and the reaction force over the open-loop window."""
    b = split_bodies(state, params)
    u_ned = body_to_ned(state.q_wxyz, params.launcher.direction_frd())
    m_q, m_r, g = params.quad_mass_kg, params.rocket.mass_kg, params.gravity_mps2
    v_q0 = math.sqrt(v_q0_squared(rocket_speed_mps, m_q, m_r, g, state.altitude_m))
    yaw = euler_from_quat(state.q_wxyz)[2]
    # The study's η' = (0, −30°, 0) is our pitch +30° (see sitl.core.frames).
    q = quat_from_euler(0.0, -math.radians(PITCH_AFTER_LAUNCH_STUDY_DEG), yaw)
    vel = body_to_ned(q, (v_q0, 0.0, 0.0))
    empty = QuadModel.create(params, rocket_loaded=False)
    # Eq. 51: position kept (the study ignores the 1 cm shift of the centre of mass).
    quad = VehicleState(state.pos_ned_m, vel, q, (0.0, 0.0, 0.0), empty.hover_rotor_speeds(), False)
    speed_h_mps = math.hypot(vel[0], vel[1])
    recoil = RecoilForce(int(round(settings.thesis_window_s * 1e6)), (0.0, 0.0, 0.0),
                         force_frd_n=(-m_q * speed_h_mps, 0.0, 0.0))
    v_r = b.rocket_vel_ned_mps
    rocket = RocketState(b.rocket_pos_ned_m, (v_r[0] + rocket_speed_mps * u_ned[0],
                                              v_r[1] + rocket_speed_mps * u_ned[1],
                                              v_r[2] + rocket_speed_mps * u_ned[2]))
    dv = (vel[0] - state.vel_ned_mps[0], vel[1] - state.vel_ned_mps[1], vel[2] - state.vel_ned_mps[2])
    return Separation(settings, quad, rocket, recoil, recoil.duration_us, empty.hover_throttles(),
                      dv, 0.0, 0.0, v_q0)
