"""The rocket after launch: a point mass under gravity and optional quadratic drag.

The study neglects the rocket's own propulsion after it leaves the launcher
(section 3.2.1), so it flies ballistically until it reaches the ground plane;
the impact point is interpolated inside the last step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from sitl.core.engines import wants_compiled
from sitl.core.frames import Vec3
from sitl.physics.wind import profile_scale

#: The steady wind over height: (base NED, steady NED, profile kind, reference height, coefficient);
#: the wind at height h is base + profile_scale(kind, h, ref, coef) * steady (see :mod:`.wind`).
WindProfile = tuple[Vec3, Vec3, int, float, float]


@dataclass(frozen=True, slots=True)
class RocketState:
    """Position and velocity of the rocket's centre of mass (NED, from home)."""

    pos_ned_m: Vec3
    vel_ned_mps: Vec3
    in_flight: bool = True


def _accel(vel: Vec3, k: float, g: float) -> Vec3:
    """Gravity plus drag ``−k |v| v`` with ``k = ½ ρ C_d A / m``."""
    if k == 0.0:
        return (0.0, 0.0, g)
    s = math.sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2])
    return (-k * s * vel[0], -k * s * vel[1], g - k * s * vel[2])


def rocket_step(state: RocketState, dt_s: float, mass_kg: float, drag_area_m2: float,
                air_density_kgm3: float, gravity_mps2: float,
                wind_ned_mps: Vec3 = (0.0, 0.0, 0.0)) -> RocketState:
    """Advance the rocket by ``dt_s`` (RK4 on position and velocity); drag acts on the
    velocity relative to the air, ``wind_ned_mps`` (held over the step)."""
    if not state.in_flight:
        return state
    k = 0.5 * air_density_kgm3 * drag_area_m2 / mass_kg
    p, v = state.pos_ned_m, state.vel_ned_mps
    wn, we, wd = wind_ned_mps

    def f(pos: Vec3, vel: Vec3) -> tuple[Vec3, Vec3]:
        a = _accel((vel[0] - wn, vel[1] - we, vel[2] - wd), k, gravity_mps2)
        return vel, a

    def ax(x: Vec3, c: float, d: Vec3) -> Vec3:
        return (x[0] + c * d[0], x[1] + c * d[1], x[2] + c * d[2])

    h = 0.5 * dt_s
    k1p, k1v = f(p, v)
    k2p, k2v = f(ax(p, h, k1p), ax(v, h, k1v))
    k3p, k3v = f(ax(p, h, k2p), ax(v, h, k2v))
    k4p, k4v = f(ax(p, dt_s, k3p), ax(v, dt_s, k3v))
    s = dt_s / 6.0
    p1 = tuple(a + s * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(p, k1p, k2p, k3p, k4p))
    v1 = tuple(a + s * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(v, k1v, k2v, k3v, k4v))
    if not math.isfinite(sum(p1) + sum(v1)):
        return RocketState(p, v, in_flight=False)  # lost: keep the last finite state, stop flying it
    if p1[2] >= 0.0:
        # Ground: interpolate the crossing of down = 0 inside the step.
        frac = p[2] / (p[2] - p1[2]) if p1[2] != p[2] else 1.0
        impact = tuple(a + frac * (b - a) for a, b in zip(p, p1))
        return RocketState((impact[0], impact[1], 0.0), v1, in_flight=False)  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]
    return RocketState(p1, v1)  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]


def wind_at(profile: WindProfile, altitude_m: float) -> Vec3:
    """The steady wind (NED, m/s) of ``profile`` at ``altitude_m``."""
    base, steady, kind, ref_alt_m, coef = profile
    scale = profile_scale(kind, altitude_m, ref_alt_m, coef)
    return (base[0] + scale * steady[0], base[1] + scale * steady[1], base[2] + scale * steady[2])


def py_coast(state: RocketState, dt_s: float, max_steps: int, mass_kg: float, drag_area_m2: float,
             air_density_kgm3: float, gravity_mps2: float, profile: WindProfile) -> tuple[RocketState, int]:
    """Up to ``max_steps`` of :func:`rocket_step`, each in the steady wind at the rocket's height,
    until the rocket lands (or is lost); returns the state and the steps taken.  The reference
    of ``_kernel.c``'s ``rocket_coast`` (:func:`coast` is the compiled one when it is built)."""
    n = 0
    while state.in_flight and n < max_steps:
        state = rocket_step(state, dt_s, mass_kg, drag_area_m2, air_density_kgm3, gravity_mps2,
                            wind_at(profile, -state.pos_ned_m[2]))
        n += 1
    return state, n


def _c_coast(state: RocketState, dt_s: float, max_steps: int, mass_kg: float, drag_area_m2: float,
             air_density_kgm3: float, gravity_mps2: float, profile: WindProfile) -> tuple[RocketState, int]:
    if not state.in_flight:
        return state, 0
    base, steady, kind, ref_alt_m, coef = profile
    p, v, flying, n = _rocket_coast(state.pos_ned_m, state.vel_ned_mps, dt_s, max_steps, mass_kg, drag_area_m2,
                                    air_density_kgm3, gravity_mps2, (*base, *steady, float(kind), ref_alt_m, coef))
    return RocketState(p, v, bool(flying)), n


coast: Callable[..., tuple[RocketState, int]] = py_coast
if wants_compiled("KERNEL"):
    try:
        # the compiled twin
        from sitl.physics._kernel import rocket_coast as _rocket_coast
        coast = _c_coast
    except ImportError:  # not built: the same flight, slower
        pass
