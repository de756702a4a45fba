"""A powered rocket's flight: on the rail, then free, to apogee and impact (3-DOF).

The rocket is a point mass whose mass falls as its motor burns
(:class:`~sitl.physics.motor.Motor`).  Forces: thrust, drag ``½ ρ C_d A |v_a| v_a``
on the air-relative velocity ``v_a`` (ISA density at the altitude), gravity.

* **On the rail** (or in the tube) it moves only along the launcher's axis ``u``:
  ``m s̈ = T − μ N − m g·u_down`` with the guide's normal force ``N = m g |u × down|``
  taking the rest of gravity; it leaves at the rail's length.
* **Drag**: a constant C_d, or one against Mach (:attr:`RocketBody.cd_mach`).
* **Free**, a stable rocket weathercocks: its nose, and so its thrust, points
  along the air-relative velocity (the 3-DOF model RocketPy calls a "point mass";
  the static margin's dynamics are left out, which is why this is 3-DOF, not 6).

Pure: states in, states out; the integrator is RK4 with the thrust curve
sampled at the stage times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.core.frames import Vec3, across
from sitl.physics import atmosphere
from sitl.physics.motor import Motor


@dataclass(frozen=True)
class RocketBody:
    """The rocket without its motor, and the motor.

    ``cd_mach``: the drag coefficient against Mach, ``((mach, cd), ...)``, linear in
    between and held beyond the ends (a transonic rise, a supersonic fall); empty:
    ``drag_coefficient`` at every speed.
    """

    dry_mass_kg: float
    diameter_m: float
    drag_coefficient: float
    motor: Motor
    cd_mach: tuple[tuple[float, float], ...] = ()
    #: the thrust's angle off the rocket's axis (rad; a nozzle set askew) and the direction it leans,
    #: around the axis (rad from the axis's right, toward its top; see sitl.core.frames.across)
    thrust_misalign_rad: float = 0.0
    thrust_misalign_azimuth_rad: float = 0.0

    @property
    def area_m2(self) -> float:
        return math.pi * 0.25 * self.diameter_m ** 2

    def cd_at(self, mach: float) -> float:
        """The drag coefficient at ``mach``."""
        table = self.cd_mach
        if not table:
            return self.drag_coefficient
        if mach <= table[0][0]:
            return table[0][1]
        for (m0, c0), (m1, c1) in zip(table, table[1:]):
            if mach <= m1:
                return c0 + (c1 - c0) * (mach - m0) / (m1 - m0)
        return table[-1][1]

    def mass(self, t_s: float) -> float:
        return self.dry_mass_kg + self.motor.mass(t_s)


@dataclass(frozen=True)
class FlightResult:
    """What :func:`fly_from_ground` reports (SI units; times from ignition)."""

    rail_exit_speed_mps: float
    rail_exit_time_s: float
    burnout_time_s: float
    burnout_speed_mps: float
    apogee_m: float
    apogee_time_s: float
    max_speed_mps: float
    max_mach: float
    flight_time_s: float
    impact_range_m: float
    impact_ned_m: Vec3
    trajectory: tuple[tuple[float, float, float, float], ...]  # (t, north, east, up), every 0.05 s


def free_derivative(pos: Vec3, vel: Vec3, t_s: float, body: RocketBody, g: float,
                    wind_ned_mps: Vec3) -> tuple[Vec3, Vec3]:
    """d(pos, vel)/dt of the free rocket (NED; thrust along the air-relative velocity)."""
    m = body.mass(t_s)
    va = (vel[0] - wind_ned_mps[0], vel[1] - wind_ned_mps[1], vel[2] - wind_ned_mps[2])
    s = math.sqrt(va[0] * va[0] + va[1] * va[1] + va[2] * va[2])
    rho = atmosphere.density_kgm3(-pos[2])
    cd = body.cd_at(s / atmosphere.speed_of_sound_mps(-pos[2])) if body.cd_mach else body.drag_coefficient
    k = 0.5 * rho * cd * body.area_m2 / m
    thrust = body.motor.thrust(t_s) / m
    if s > 1e-9:
        a = (thrust / s - k * s)
        acc = (a * va[0], a * va[1], a * va[2] + g)
        if body.thrust_misalign_rad and thrust:
            # The thrust leans off the axis (the air-relative velocity) by the misalignment, in a
            # direction fixed to that axis's frame; the part along the axis shrinks by its cosine.
            u = (va[0] / s, va[1] / s, va[2] / s)
            r, up = across(u)
            d, az = body.thrust_misalign_rad, body.thrust_misalign_azimuth_rad
            side, back = thrust * math.sin(d), thrust * (1.0 - math.cos(d))
            c, sn = math.cos(az), math.sin(az)
            acc = tuple(acc[i] - back * u[i] + side * (c * r[i] + sn * up[i]) for i in range(3))  # type: ignore[assignment]  # a 3-vector built by a generator
    else:
        acc = (0.0, 0.0, g)
    return vel, acc


def free_step(pos: Vec3, vel: Vec3, t_s: float, dt_s: float, body: RocketBody, g: float,
              wind_ned_mps: Vec3 = (0.0, 0.0, 0.0)) -> tuple[Vec3, Vec3]:
    """One RK4 step of the free flight."""
    def add(a: Vec3, b: Vec3, h: float) -> Vec3:
        return (a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2])

    h = 0.5 * dt_s
    k1p, k1v = free_derivative(pos, vel, t_s, body, g, wind_ned_mps)
    k2p, k2v = free_derivative(add(pos, k1p, h), add(vel, k1v, h), t_s + h, body, g, wind_ned_mps)
    k3p, k3v = free_derivative(add(pos, k2p, h), add(vel, k2v, h), t_s + h, body, g, wind_ned_mps)
    k4p, k4v = free_derivative(add(pos, k3p, dt_s), add(vel, k3v, dt_s), t_s + dt_s, body, g, wind_ned_mps)
    s = dt_s / 6.0
    p = tuple(pos[i] + s * (k1p[i] + 2 * k2p[i] + 2 * k3p[i] + k4p[i]) for i in range(3))
    v = tuple(vel[i] + s * (k1v[i] + 2 * k2v[i] + 2 * k3v[i] + k4v[i]) for i in range(3))
    return p, v  # type: ignore[return-value]  # a vector built by a generator: mypy sees tuple[float, ...]


def rail_acceleration(t_s: float, body: RocketBody, u_ned: Vec3, g: float, friction: float,
                      frame_accel_ned: Vec3 = (0.0, 0.0, 0.0)) -> float:
    """The rocket's acceleration along the rail (m/s²) relative to a launcher accelerating at
    ``frame_accel_ned``: thrust, minus friction on the guide's normal force, plus the part of
    (gravity − the frame's acceleration) along the axis (negative for an axis pointing up).
    Never negative while the motor burns (the rocket rests on its stop)."""
    m = body.mass(t_s)
    geff = (-frame_accel_ned[0], -frame_accel_ned[1], g - frame_accel_ned[2])  # what the rocket "feels"
    along = geff[0] * u_ned[0] + geff[1] * u_ned[1] + geff[2] * u_ned[2]
    normal = math.sqrt(max(0.0, geff[0] ** 2 + geff[1] ** 2 + geff[2] ** 2 - along * along))
    a = body.motor.thrust(t_s) / m - friction * normal + along
    return max(a, 0.0) if t_s < body.motor.burn_time_s else a


def rail_step(t_s: float, s_m: float, sd_mps: float, dt_s: float, body: RocketBody, u_ned: Vec3, g: float,
              friction: float) -> tuple[float, float]:
    """One step along the rail, (s, s') → (s, s') after ``dt_s``: RK4 on s'' = a(t), whose
    acceleration depends on time alone (the thrust curve and the burning mass)."""
    a1 = rail_acceleration(t_s, body, u_ned, g, friction)
    a2 = rail_acceleration(t_s + 0.5 * dt_s, body, u_ned, g, friction)
    a4 = rail_acceleration(t_s + dt_s, body, u_ned, g, friction)
    return (s_m + dt_s * sd_mps + dt_s * dt_s / 6.0 * (a1 + 2 * a2),
            sd_mps + dt_s / 6.0 * (a1 + 4 * a2 + a4))


def fly_from_ground(body: RocketBody, rail_length_m: float, elevation_deg: float, heading_deg: float = 0.0,
                    friction: float = 0.0, g: float = 9.80665, wind_ned_mps: Vec3 = (0.0, 0.0, 0.0),
                    dt_s: float = 0.001, max_time_s: float = 600.0) -> FlightResult:
    """The rocket from a rail on the ground to its impact (see the module docstring)."""
    el, hd = math.radians(elevation_deg), math.radians(heading_deg)
    u = (math.cos(el) * math.cos(hd), math.cos(el) * math.sin(hd), -math.sin(el))
    t, s, sd = 0.0, 0.0, 0.0
    # On the rail: s along the axis (RK4 on s, s').
    while s < rail_length_m:
        if t > body.motor.burn_time_s and sd <= 0.0:
            raise ValueError("the motor cannot lift the rocket off the rail")
        s_new, sd_new = rail_step(t, s, sd, dt_s, body, u, g, friction)
        if s_new >= rail_length_m:
            frac = (rail_length_m - s) / (s_new - s) if s_new > s else 1.0
            t += frac * dt_s
            sd = sd + frac * (sd_new - sd)
            s = rail_length_m
            break
        t, s, sd = t + dt_s, s_new, sd_new
    exit_t, exit_v = t, sd
    pos: Vec3 = (u[0] * s, u[1] * s, u[2] * s)
    vel: Vec3 = (u[0] * sd, u[1] * sd, u[2] * sd)
    apogee, apogee_t, vmax, mach = -pos[2], t, sd, sd / atmosphere.speed_of_sound_mps(0.0)
    traj = [(t, pos[0], pos[1], -pos[2])]
    next_sample = t + 0.05
    burnout_speed = sd if t >= body.motor.burn_time_s else None
    while t < max_time_s:
        new_pos, new_vel = free_step(pos, vel, t, dt_s, body, g, wind_ned_mps)
        if new_pos[2] >= 0.0:
            frac = pos[2] / (pos[2] - new_pos[2]) if new_pos[2] != pos[2] else 1.0
            impact = tuple(pos[i] + frac * (new_pos[i] - pos[i]) for i in range(3))
            t += frac * dt_s
            traj.append((t, impact[0], impact[1], 0.0))
            return FlightResult(exit_v, exit_t, body.motor.burn_time_s,
                                burnout_speed if burnout_speed is not None else vmax, apogee, apogee_t, vmax, mach, t,
                                math.hypot(impact[0], impact[1]), (impact[0], impact[1], 0.0), tuple(traj))
        pos, vel = new_pos, new_vel
        t += dt_s
        speed = math.sqrt(vel[0] ** 2 + vel[1] ** 2 + vel[2] ** 2)
        if burnout_speed is None and t >= body.motor.burn_time_s:
            burnout_speed = speed
        vmax = max(vmax, speed)
        mach = max(mach, speed / atmosphere.speed_of_sound_mps(-pos[2]))
        if -pos[2] > apogee:
            apogee, apogee_t = -pos[2], t
        if t >= next_sample:
            traj.append((t, pos[0], pos[1], -pos[2]))
            next_sample += 0.05
    raise ValueError(f"the rocket was still flying after {max_time_s:g} s")
