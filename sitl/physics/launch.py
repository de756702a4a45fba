"""Rocket separation and the recoil models (BRIEF §3).

At launch the rocket's mass leaves the vehicle: the state, which followed the
centre of mass of quadcopter + rocket, now follows the quadcopter's own centre
of mass, and the rocket becomes a separate body.  Then a recoil model acts:

``momentum``
    Linear momentum is exchanged at the launcher mount ``r`` (FRD, from the
    quadcopter's centre of mass).  The rocket leaves at ``v_rel`` relative to
    the launcher along its axis ``u``.  Of the rocket's momentum gain, a share
    ``f`` (the recoil fraction) is pushed off the launcher; the rest comes from
    its exhaust.  Newton's third law on the launcher push ``J`` and the relative
    velocity give::

        J = v_rel · f m_r m_q / (m_q + f m_r)
        Δv_quad = −J/m_q u          Δω_quad = I_q⁻¹ (r × (−J u))
        Δv_rocket = J/(f m_r) u     (the exhaust carries −J (1/f − 1) u)

    so the momentum of quadcopter + rocket + exhaust is conserved exactly, and
    with ``f = 1`` (a gun) that of quadcopter + rocket alone.  With a pulse
    duration the launcher push is a constant world-fixed force ``−J u / T`` at
    the mount for ``T`` seconds instead of an impulse.

``thesis``
    The study's state jump (Eq. 51-54): position kept, attitude η' = (0, −30°,
    0) in the study's frame (our pitch +30°, nose up; yaw kept), body velocity
    (v_q0, 0, 0) with v_q0 from Eq. 38, ω' = 0; then for an open-loop window
    the thrust is held at m_q g with equal rotors and the reaction force
    F_r = m_q |ẋ'| = m_q cos30° v_q0 (Eq. 58, exact trigonometry) pushes along
    body −x.  The rocket leaves at v_rel along the launcher.  This is not
    momentum-conserving; it is the study's model, for reproduction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.core.frames import Vec3, body_to_ned, cross, euler_from_quat, ned_to_body, quat_from_euler
from sitl.physics.model import ExternalWrench, QuadModel, VehicleState
from sitl.physics.params import LauncherParams, VehicleParams
from sitl.physics.rocket import RocketState
from sitl.physics.rigid_body import invert3
from sitl.thesis import PITCH_AFTER_LAUNCH_STUDY_DEG, min_launch_velocity, v_q0_squared


@dataclass(frozen=True, slots=True)
class LaunchSettings:
    """The recoil model and its settings for one launch (vehicle defaults + overrides)."""

    model: str
    recoil_fraction: float
    pulse_duration_s: float
    thesis_window_s: float


@dataclass(frozen=True, slots=True)
class Refusal:
    """Why a launch cannot happen.  ``temporary``: it might work later (state, not input)."""

    code: str
    reason: str
    temporary: bool


def resolve_settings(launcher: LauncherParams, model: str | None = None,
                     recoil_fraction: float | None = None, pulse_duration_s: float | None = None,
                     thesis_window_s: float | None = None) -> LaunchSettings | Refusal:
    """Vehicle defaults with per-launch overrides (None keeps the default), checked."""
    s = LaunchSettings(
        model if model is not None else launcher.recoil_model,
        launcher.recoil_fraction if recoil_fraction is None else recoil_fraction,
        launcher.pulse_duration_s if pulse_duration_s is None else pulse_duration_s,
        launcher.thesis_window_s if thesis_window_s is None else thesis_window_s,
    )
    if s.model not in ("momentum", "thesis"):
        return Refusal("bad_setting", f"unknown recoil model {s.model!r}", False)
    if not (math.isfinite(s.recoil_fraction) and 0.0 < s.recoil_fraction <= 1.0):
        return Refusal("bad_setting", f"recoil fraction must be in (0, 1], got {s.recoil_fraction}", False)
    if not (math.isfinite(s.pulse_duration_s) and 0.0 <= s.pulse_duration_s <= 5.0):
        return Refusal("bad_setting", f"pulse duration must be 0..5 s, got {s.pulse_duration_s}", False)
    if not (math.isfinite(s.thesis_window_s) and 0.0 <= s.thesis_window_s <= 600.0):
        return Refusal("bad_setting", f"open-loop window must be 0..600 s, got {s.thesis_window_s}", False)
    return s


#: The launcher's rating: faster than this is not a launch a 1 kg hobby rocket can make
#: (and the physics would be asked to integrate nonsense).
MAX_LAUNCH_SPEED_MPS = 500.0


def check_launch_request(rocket_speed_mps: float, rocket_loaded: bool) -> Refusal | None:
    """What is wrong with the request itself, whatever the vehicle's state (None: nothing)."""
    if not math.isfinite(rocket_speed_mps):
        return Refusal("not_finite", f"launch velocity must be a finite number, got {rocket_speed_mps}", False)
    if rocket_speed_mps <= 0.0:
        return Refusal("not_positive", f"launch velocity must be positive, got {rocket_speed_mps:g} m/s", False)
    if rocket_speed_mps > MAX_LAUNCH_SPEED_MPS:
        return Refusal("too_fast", f"launch velocity {rocket_speed_mps:g} m/s is above the launcher's "
                                   f"{MAX_LAUNCH_SPEED_MPS:g} m/s", False)
    if not rocket_loaded:
        return Refusal("no_rocket", "no rocket loaded (reset the scenario to reload)", False)
    return None


def check_launch(rocket_speed_mps: float, settings: LaunchSettings, state: VehicleState,
                 rocket_loaded: bool, armed: bool, params: VehicleParams) -> Refusal | None:
    """The physical interlocks; None when the launch can go ahead."""
    refusal = check_launch_request(rocket_speed_mps, rocket_loaded)
    if refusal is not None:
        return refusal
    if not armed:
        return Refusal("disarmed", "vehicle is disarmed", True)
    if state.landed:
        return Refusal("on_ground", "vehicle is on the ground", True)
    if settings.model == "thesis":
        h0 = state.altitude_m
        m_q, m_r, g = params.quad_mass_kg, params.rocket.mass_kg, params.gravity_mps2
        if v_q0_squared(rocket_speed_mps, m_q, m_r, g, h0) < 0.0:
            v_min = min_launch_velocity(m_q, m_r, g, h0) if m_q > m_r else float("inf")
            return Refusal(
                "infeasible",
                f"thesis model: {rocket_speed_mps:g} m/s is below the minimum {v_min:.4f} m/s at "
                f"{h0:.1f} m (Eq. 38 has no real solution)", False)
    return None


@dataclass(frozen=True, slots=True)
class RecoilForce:
    """A force on the quadcopter after separation, for ``duration_us``.

    Exactly one of ``force_frd_n`` (body-fixed) and ``force_ned_n`` (world-fixed)
    is set; it acts at ``point_frd_m`` from the quadcopter's centre of mass.
    """

    duration_us: int
    point_frd_m: Vec3
    force_frd_n: Vec3 | None = None
    force_ned_n: Vec3 | None = None

    def wrench(self, q_wxyz: tuple[float, float, float, float], fraction: float = 1.0) -> ExternalWrench:
        """The force and its torque about the CoM in the body frame at attitude ``q``."""
        f = self.force_frd_n if self.force_frd_n is not None else ned_to_body(q_wxyz, self.force_ned_n)
        f = (f[0] * fraction, f[1] * fraction, f[2] * fraction)
        return ExternalWrench(f, cross(self.point_frd_m, f))


@dataclass(frozen=True, slots=True)
class Separation:
    """What the launch did, for the caller to carry on with."""

    settings: LaunchSettings
    quad: VehicleState
    rocket: RocketState
    recoil: RecoilForce | None
    #: how long the motors must be held open-loop at ``hold_throttle`` (µs; thesis model)
    hold_us: int
    hold_throttle: tuple[float, float, float, float] | None
    #: the quadcopter's velocity change (NED, m/s), from the impulse or the state jump
    recoil_velocity_ned_mps: Vec3
    #: push of the launcher on the quadcopter (N·s; momentum model) and of the exhaust on the rocket
    launcher_impulse_ns: float
    exhaust_impulse_ns: float
    #: the study's v_q0 (thesis model) or the recoil speed |Δv| (momentum)
    quad_speed_mps: float


def _split_bodies(state: VehicleState, params: VehicleParams) -> tuple[Vec3, Vec3, Vec3, Vec3]:
    """Centre-of-mass positions and velocities (NED) of quadcopter and rocket before the push."""
    com = params.mass_properties(True).com_frd_m
    r = params.launcher.mount_frd_m
    q, w = state.q_wxyz, state.omega_frd_radps
    dq = (-com[0], -com[1], -com[2])
    dr = (r[0] - com[0], r[1] - com[1], r[2] - com[2])
    p, v = state.pos_ned_m, state.vel_ned_mps
    pq = body_to_ned(q, dq)
    pr = body_to_ned(q, dr)
    vq = body_to_ned(q, cross(w, dq))
    vr = body_to_ned(q, cross(w, dr))
    return (
        (p[0] + pq[0], p[1] + pq[1], p[2] + pq[2]),
        (v[0] + vq[0], v[1] + vq[1], v[2] + vq[2]),
        (p[0] + pr[0], p[1] + pr[1], p[2] + pr[2]),
        (v[0] + vr[0], v[1] + vr[1], v[2] + vr[2]),
    )


def separate(state: VehicleState, rocket_speed_mps: float, settings: LaunchSettings,
             params: VehicleParams, dt_us: int) -> Separation:
    """Separate the rocket from a vehicle in ``state`` (the checks have passed)."""
    p_q, v_q, p_r, v_r = _split_bodies(state, params)
    u_frd = params.launcher.direction_frd()
    u_ned = body_to_ned(state.q_wxyz, u_frd)
    if settings.model == "thesis":
        return _separate_thesis(state, rocket_speed_mps, settings, params, p_r, v_r, u_ned)
    m_q, m_r, f = params.quad_mass_kg, params.rocket.mass_kg, settings.recoil_fraction
    j = rocket_speed_mps * f * m_r * m_q / (m_q + f * m_r)
    rocket = RocketState(p_r, tuple(a + j / (f * m_r) * b for a, b in zip(v_r, u_ned)))  # type: ignore[arg-type]
    dv = tuple(-j / m_q * b for b in u_ned)
    r = params.launcher.mount_frd_m
    pulse_us = int(round(settings.pulse_duration_s * 1e6))
    if pulse_us < dt_us:
        # An impulse: apply it now.
        i_inv = invert3(params.quad_inertia_kgm2)
        dl = cross(r, tuple(-j * c for c in u_frd))
        dw = tuple(sum(i_inv[i][k] * dl[k] for k in range(3)) for i in range(3))
        quad = VehicleState(p_q, tuple(a + b for a, b in zip(v_q, dv)),  # type: ignore[arg-type]
                            state.q_wxyz, tuple(a + b for a, b in zip(state.omega_frd_radps, dw)),  # type: ignore[arg-type]
                            state.rotor_radps, False)
        recoil = None
    else:
        quad = VehicleState(p_q, v_q, state.q_wxyz, state.omega_frd_radps, state.rotor_radps, False)
        force = tuple(-j / settings.pulse_duration_s * b for b in u_ned)
        recoil = RecoilForce(pulse_us, r, force_ned_n=force)  # type: ignore[arg-type]
    return Separation(settings, quad, rocket, recoil, 0, None, dv,  # type: ignore[arg-type]
                      j, j * (1.0 / f - 1.0), math.sqrt(sum(c * c for c in dv)))


def _separate_thesis(state: VehicleState, rocket_speed_mps: float, settings: LaunchSettings,
                     params: VehicleParams, p_r: Vec3, v_r: Vec3, u_ned: Vec3) -> Separation:
    m_q, m_r, g = params.quad_mass_kg, params.rocket.mass_kg, params.gravity_mps2
    v_q0 = math.sqrt(v_q0_squared(rocket_speed_mps, m_q, m_r, g, state.altitude_m))
    yaw = euler_from_quat(state.q_wxyz)[2]
    # The study's η' = (0, −30°, 0) is our pitch +30° (see sitl.core.frames).
    q = quat_from_euler(0.0, -math.radians(PITCH_AFTER_LAUNCH_STUDY_DEG), yaw)
    vel = body_to_ned(q, (v_q0, 0.0, 0.0))
    empty = QuadModel.create(params, rocket_loaded=False)
    hover = empty.hover_rotor_speeds()
    # Eq. 51: position kept (the study ignores the 1 cm shift of the centre of mass).
    quad = VehicleState(state.pos_ned_m, vel, q, (0.0, 0.0, 0.0), hover, False)
    speed_h = math.hypot(vel[0], vel[1])
    recoil = RecoilForce(int(round(settings.thesis_window_s * 1e6)), (0.0, 0.0, 0.0),
                         force_frd_n=(-m_q * speed_h, 0.0, 0.0))
    rocket = RocketState(p_r, tuple(a + rocket_speed_mps * b for a, b in zip(v_r, u_ned)))  # type: ignore[arg-type]
    dv = tuple(a - b for a, b in zip(vel, state.vel_ned_mps))
    return Separation(settings, quad, rocket, recoil, recoil.duration_us, empty.hover_throttles(),
                      dv, 0.0, 0.0, v_q0)  # type: ignore[arg-type]
