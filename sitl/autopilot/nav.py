"""Straight-line navigation: a target point that moves along a segment.

Like ArduCopter's ``AC_WPNav``, the vehicle does not chase the destination
directly.  A target point (the "carrot") travels from the start to the end of
the segment with an acceleration-limited speed that brakes in time to stop at
the end, and the position controller tracks it with its velocity as
feedforward.  If the vehicle falls more than a leash behind, the carrot waits.
The result is a straight path, the commanded speeds, and no overshoot.
"""

from __future__ import annotations

import math

from sitl.core.frames import Vec3

LEASH_M = 4.0
#: Within this of its end (m) a path is done: the carrot snaps to the end and stops (the quiet C loop
#: is given the same number).
PATH_END_TOL_M = 1e-3


class PathFollower:
    """A carrot moving from ``start`` to ``end`` (NED, m)."""

    def __init__(self, start: Vec3, end: Vec3, speed_h_mps: float, speed_up_mps: float,
                 speed_dn_mps: float, accel_h_mps2: float, accel_z_mps2: float) -> None:
        self.start, self.end = start, end
        d = (end[0] - start[0], end[1] - start[1], end[2] - start[2])
        self.length_m = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
        n = self.length_m if self.length_m > 1e-9 else 1.0
        self.dir = (d[0] / n, d[1] / n, d[2] / n)
        self._speed_v = speed_dn_mps if self.dir[2] > 0 else speed_up_mps
        self.a_max = self._along(accel_h_mps2, accel_z_mps2)
        self.v_max = self._along(speed_h_mps, self._speed_v)
        self.s_m = 0.0
        self.speed_mps = 0.0

    def _along(self, horizontal: float, vertical: float) -> float:
        """The largest value along the path whose components respect both limits."""
        h = math.hypot(self.dir[0], self.dir[1])
        v = abs(self.dir[2])
        out = min(horizontal / h if h > 1e-9 else math.inf, vertical / v if v > 1e-9 else math.inf)
        return out if math.isfinite(out) else 1.0

    @property
    def done(self) -> bool:
        """True once the carrot has stopped at the end."""
        return self.s_m >= self.length_m

    def set_speed(self, speed_h_mps: float) -> None:
        """Change the horizontal speed limit mid-segment (DO_CHANGE_SPEED)."""
        self.v_max = self._along(speed_h_mps, self._speed_v)

    def update(self, dt_s: float, vehicle_pos: Vec3) -> tuple[Vec3, Vec3]:
        """Advance the carrot; returns its position and velocity (NED)."""
        if self.done:
            return self.end, (0.0, 0.0, 0.0)
        carrot = self.position()
        d0, d1, d2 = carrot[0] - vehicle_pos[0], carrot[1] - vehicle_pos[1], carrot[2] - vehicle_pos[2]
        lag = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)  # written out, as _quiet.c has it
        remaining = self.length_m - self.s_m
        target = min(self.v_max, math.sqrt(2.0 * self.a_max * remaining))
        if lag > LEASH_M:
            target = 0.0
        step = self.a_max * dt_s
        self.speed_mps += max(-step, min(step, target - self.speed_mps))
        self.s_m = min(self.length_m, self.s_m + self.speed_mps * dt_s)
        if self.length_m - self.s_m < PATH_END_TOL_M:
            self.s_m, self.speed_mps = self.length_m, 0.0
        v = self.speed_mps
        return self.position(), (self.dir[0] * v, self.dir[1] * v, self.dir[2] * v)

    def position(self) -> Vec3:
        """Where the carrot is now."""
        s = self.s_m
        return (self.start[0] + self.dir[0] * s, self.start[1] + self.dir[1] * s,
                self.start[2] + self.dir[2] * s)


def stopping_point(pos: Vec3, vel: Vec3, accel_h_mps2: float, accel_z_mps2: float) -> Vec3:
    """Where the vehicle would stop braking at the given accelerations (NED)."""
    def stop(p: float, v: float, a: float) -> float:
        return p + v * abs(v) / (2.0 * a) if a > 0 else p
    return (stop(pos[0], vel[0], accel_h_mps2), stop(pos[1], vel[1], accel_h_mps2),
            stop(pos[2], vel[2], accel_z_mps2))
