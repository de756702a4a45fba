"""The ``tube`` recoil model: the rocket's own motor fires it out of a launch tube.

The rocket's velocity is not given: it is what the motor's thrust curve
(:mod:`sitl.physics.motor`) makes of it along ``launcher.tube.length_m``.  In the
tube the rocket moves only along the launcher's axis ``u``, under its thrust,
friction ``μ N`` on the guide's normal force ``N = m_r |g⊥|`` and the part of
gravity along the axis (:func:`sitl.physics.rocket_flight.rail_acceleration`;
the tube phase lasts about a tenth of a second, in which the hovering vehicle's
own acceleration is neglected).  The vehicle, whose mass is its own from
ignition, feels step by step (:func:`load_profile`) what keeps the rocket in the
tube: the guide's support ``m_r g⊥`` (the rocket's mass burning away), the
friction ``μ N`` forward, and the fraction ``plume_fraction`` of the thrust whose
exhaust strikes the airframe, backwards, all at the rocket's centre of mass as
it slides from the mount to the muzzle: the moving mass's weight turns the
vehicle more as the rocket goes forward.  (A rail is this model with
``plume_fraction`` 0: nothing confines the exhaust; the launcher's kind is the
recoil model, ``tube`` here, ``momentum`` or ``thesis`` for an impulsive one.)
The rocket leaves at the muzzle, at the exit time and speed that integration
gives, and flies on under thrust (:mod:`sitl.physics.rocket_flight`).

Momentum: the rocket gains ``∫ T dt`` of the exhaust's push less what friction
and gravity take; the vehicle gets only the forces above, so the exhaust's
momentum (which leaves the system, save the plume fraction) is never counted
as a recoil, unlike a gun.
"""

from __future__ import annotations

import math

from sitl.core.frames import Vec3, body_to_ned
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
from sitl.physics.rocket_flight import RocketBody, rail_step

NAME = "tube"
SUMMARY = ("the rocket's own motor (a thrust curve) drives it out of a launch tube; "
           "the vehicle feels the guide, friction and plume")
#: The tube phase is integrated with this step (s).
TUBE_DT_S = 1e-4


def body_of(params: VehicleParams) -> RocketBody:
    """The rocket as :mod:`~sitl.physics.rocket_flight` flies it (C_d A from ``drag_area_m2``)."""
    motor = params.rocket.motor
    assert motor is not None
    # rocket_flight takes a diameter and a C_d; the vehicle file gives C_d·A: a unit C_d on that area
    # (a Mach table of C_d·A becomes one of C_d on the same reference area).
    r = params.rocket
    ref = r.drag_area_m2 or (r.drag_area_mach_m2[0][1] if r.drag_area_mach_m2 else 0.0)
    table = tuple((m, cda / ref) for m, cda in r.drag_area_mach_m2) if ref > 0.0 else ()
    return RocketBody(r.dry_mass_kg, math.sqrt(4.0 * ref / math.pi), 1.0, motor, table)


def tube_phase(params: VehicleParams, u_ned: tuple[float, float, float],
               travel: list[tuple[float, float]] | None = None) -> tuple[float, float, float, float, float]:
    """Integrate the rocket along the tube: (exit time s, exit speed m/s, impulse of the thrust N·s,
    of friction N·s, largest thrust N) — see the module docstring.  ``travel``, if given, gets
    ``(t, s)``: how far along the tube the rocket is (m) at each integration step."""
    body = body_of(params)
    g, mu, length = params.gravity_mps2, params.launcher.tube_friction, params.launcher.tube_length_m
    t = s = sd = 0.0
    thrust_impulse = friction_impulse = peak = 0.0
    geff_perp = math.sqrt(max(0.0, g * g - (g * u_ned[2]) ** 2))
    dt = TUBE_DT_S
    while s < length:
        if t > body.motor.burn_time_s + 1.0:
            raise ValueError("the motor cannot push the rocket out of the tube")
        s_new, sd_new = rail_step(t, s, sd, dt, body, u_ned, g, mu)
        f = body.motor.thrust(t + 0.5 * dt)
        frac = 1.0
        if s_new >= length:
            frac = (length - s) / (s_new - s) if s_new > s else 1.0
        thrust_impulse += f * dt * frac
        friction_impulse += mu * body.mass(t) * geff_perp * dt * frac
        peak = max(peak, f)
        if frac < 1.0:
            if travel is not None:
                travel.append((t + frac * dt, length))
            return t + frac * dt, sd + frac * (sd_new - sd), thrust_impulse, friction_impulse, peak
        t, s, sd = t + dt, s_new, sd_new
        if travel is not None:
            travel.append((t, s))
    return t, sd, thrust_impulse, friction_impulse, peak


def load_profile(params: VehicleParams, u_ned: Vec3, u_frd: Vec3, travel: list[tuple[float, float]],
                 step_us: int, duration_us: int) -> tuple[tuple[Vec3, Vec3], ...]:
    """What the vehicle feels in each physics step while the rocket is in the tube, and where:
    the guide carries the rocket's weight across the axis (its mass burning away), friction on
    that normal force drags forward, the plume fraction of the thrust pushes back, all at the
    rocket's centre of mass as it slides along the tube (so its weight's moment grows as it goes).
    ``((force_ned_n, point_frd_m), ...)``, sampled at the middle of each step."""
    body = body_of(params)
    la = params.launcher
    g = params.gravity_mps2
    g_along = g * u_ned[2]
    g_perp = (-g_along * u_ned[0], -g_along * u_ned[1], g - g_along * u_ned[2])
    normal = math.sqrt(max(0.0, g * g - g_along * g_along))
    out = []
    j = 0
    n = -(-duration_us // step_us)
    for k in range(n):
        t = min((k + 0.5) * step_us, duration_us) * 1e-6
        while j + 1 < len(travel) and travel[j + 1][0] < t:
            j += 1
        (t0, s0), (t1, s1) = travel[j], travel[min(j + 1, len(travel) - 1)]
        s = s0 if t1 <= t0 else s0 + (s1 - s0) * (t - t0) / (t1 - t0)
        m = body.mass(t)
        axial = la.tube_friction * m * normal - la.plume_fraction * body.motor.thrust(t)
        force = (m * g_perp[0] + axial * u_ned[0], m * g_perp[1] + axial * u_ned[1], m * g_perp[2] + axial * u_ned[2])
        point = (la.mount_frd_m[0] + u_frd[0] * s, la.mount_frd_m[1] + u_frd[1] * s, la.mount_frd_m[2] + u_frd[2] * s)
        out.append((force, point))
    return tuple(out)


def check(rocket_speed_mps: float | None, settings: LaunchSettings, state: VehicleState,
          params: VehicleParams) -> Refusal | None:
    """The tube needs a motor and a tube in the vehicle file."""
    if params.rocket.motor is None or params.launcher.tube_length_m <= 0.0:
        return Refusal("bad_setting", "tube model: the vehicle has no rocket.motor or launcher.tube", False)
    return None


def separate(state: VehicleState, rocket_speed_mps: float | None, settings: LaunchSettings,
             params: VehicleParams, dt_us: int) -> Separation:
    """Ignition: the vehicle carries itself from now on; the rocket leaves at the muzzle later."""
    b = split_bodies(state, params)
    u_frd = params.launcher.direction_frd()
    u = body_to_ned(state.q_wxyz, u_frd)
    travel: list[tuple[float, float]] = [(0.0, 0.0)]
    t_exit, v_exit, thrust_j, friction_j, peak = tube_phase(params, u, travel)
    duration_us = max(1, int(round(t_exit * 1e6)))
    profile = load_profile(params, u, u_frd, travel, dt_us, duration_us)
    # The impulse the vehicle gets (the last step partial, as the simulation applies it) and the
    # average load, for the record (and what a caller without the profile would apply).
    weights = [min(dt_us, duration_us - k * dt_us) * 1e-6 for k in range(len(profile))]
    force = tuple(sum(f[i] * w for (f, _), w in zip(profile, weights)) / t_exit for i in range(3))
    recoil = RecoilForce(duration_us, params.launcher.mount_frd_m, force_ned_n=force,  # type: ignore[arg-type]  # a 3-vector built by a generator: mypy sees tuple[float, ...]
                         profile=profile, profile_step_us=dt_us)
    empty = QuadModel.create(params, rocket_loaded=False)
    quad = VehicleState(b.quad_pos_ned_m, b.quad_vel_ned_mps, state.q_wxyz, state.omega_frd_radps,
                        state.rotor_radps, False)
    # Where the rocket will leave: computed by the simulation at the exit time from the vehicle's
    # state then (the muzzle moves with the vehicle); this is the state at ignition, for the record.
    rocket = RocketState(b.rocket_pos_ned_m, b.rocket_vel_ned_mps)
    impulse = math.sqrt(sum((f * t_exit) ** 2 for f in force))
    dv = tuple(f * t_exit / empty.mass.mass_kg for f in force)
    return Separation(settings, quad, rocket, recoil, 0, None, dv, impulse, thrust_j,  # type: ignore[arg-type]  # 3-vectors built by generators: mypy sees tuple[float, ...]
                      math.sqrt(sum(x * x for x in dv)), tube_exit_us=duration_us, tube_exit_speed_mps=v_exit,
                      tube_peak_thrust_n=peak)
