"""What every recoil model shares: the launch settings, refusals, the separation record.

A recoil model is a module with two functions (see :mod:`sitl.physics.recoil`):

``check(rocket_speed_mps, settings, state, params) -> Refusal | None``
    whether the model can make this launch at all (the generic checks, a finite
    positive velocity below the launcher's rating and a rocket on board, have
    passed already);
``separate(state, rocket_speed_mps, settings, params, dt_us) -> Separation``
    the state change of the separation and the force, if any, that acts on the
    quadcopter afterwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.core.frames import Vec3, body_to_ned, cross, ned_to_body
from sitl.physics.model import ExternalWrench, VehicleState
from sitl.physics.vehicle_params import VehicleParams
from sitl.physics.rocket_ballistic import RocketState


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


@dataclass(frozen=True, slots=True)
class RecoilForce:
    """A force on the quadcopter after separation, for ``duration_us``.

    Exactly one of ``force_frd_n`` (body-fixed) and ``force_ned_n`` (world-fixed)
    is set; it acts at ``point_frd_m`` from the quadcopter's centre of mass.  A
    ``profile`` instead gives both for each ``profile_step_us`` since the start,
    ``((force_ned_n, point_frd_m), ...)``: a load that changes and moves (the rocket
    sliding along its tube), the last entry held to the end (``profile_frd``: the
    forces in the body frame).
    """

    duration_us: int
    point_frd_m: Vec3
    force_frd_n: Vec3 | None = None
    force_ned_n: Vec3 | None = None
    profile: tuple[tuple[Vec3, Vec3], ...] = ()
    profile_step_us: int = 1000
    #: the profile's forces are body-fixed (FRD) instead of NED: a rocket stuck in its tube pushes
    #: along the tube as the airframe turns
    profile_frd: bool = False

    def wrench(self, q_wxyz: tuple[float, float, float, float], fraction: float = 1.0,
               elapsed_us: int = 0) -> ExternalWrench:
        """The force and its torque about the CoM in the body frame at attitude ``q``,
        ``elapsed_us`` after the start."""
        point = self.point_frd_m
        if self.profile:
            force, point = self.profile[min(elapsed_us // self.profile_step_us, len(self.profile) - 1)]
            f = force if self.profile_frd else ned_to_body(q_wxyz, force)
        elif self.force_frd_n is not None:
            f = self.force_frd_n
        else:
            assert self.force_ned_n is not None  # exactly one of the two is given
            f = ned_to_body(q_wxyz, self.force_ned_n)
        f = (f[0] * fraction, f[1] * fraction, f[2] * fraction)
        return ExternalWrench(f, cross(point, f))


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
    #: ``tube`` model: when the rocket leaves the muzzle (µs after ignition; 0: at once), its speed
    #: relative to the launcher then, and the motor's largest thrust in the tube
    tube_exit_us: int = 0
    tube_exit_speed_mps: float = 0.0
    tube_peak_thrust_n: float = 0.0


@dataclass(frozen=True, slots=True)
class Bodies:
    """Centre-of-mass positions and velocities (NED) of quadcopter and rocket before the push."""

    quad_pos_ned_m: Vec3
    quad_vel_ned_mps: Vec3
    rocket_pos_ned_m: Vec3
    rocket_vel_ned_mps: Vec3


def split_bodies(state: VehicleState, params: VehicleParams) -> Bodies:
    """Where the two bodies are and how they move, from the state of the loaded vehicle.

    The state follows the centre of mass of quadcopter + rocket; each body's own
    centre of mass moves with the rigid body's rotation about it.
    """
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
    return Bodies(
        (p[0] + pq[0], p[1] + pq[1], p[2] + pq[2]),
        (v[0] + vq[0], v[1] + vq[1], v[2] + vq[2]),
        (p[0] + pr[0], p[1] + pr[1], p[2] + pr[2]),
        (v[0] + vr[0], v[1] + vr[1], v[2] + vr[2]),
    )


def norm(v: Vec3) -> float:
    """Euclidean length."""
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
