"""Where the nose points in GUIDED and AUTO: MAV_CMD_CONDITION_YAW and the region of interest.

ArduCopter's "auto yaw": CONDITION_YAW turns to a heading (absolute, or
relative to the current one) at a rate (0: ``ATC_SLEW_YAW``, as ArduCopter) in a direction
(-1 counter-clockwise, 1 clockwise, 0 the shorter way); DO_SET_ROI_LOCATION
keeps the nose on a point until DO_SET_ROI_NONE.  Both act in GUIDED and AUTO
(the modes that steer the heading themselves) and are forgotten when the mode
changes, as in ArduCopter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.autopilot.outcome import ACCEPTED, Outcome, Result, denied
from sitl.core.frames import Vec3

TWO_PI = 2.0 * math.pi
#: Closer than this horizontally (m), the bearing to a region of interest is meaningless: hold heading.
ROI_MIN_DISTANCE_M = 1.0


def wrap_pi(a: float) -> float:
    """``a`` in (-π, π]."""
    return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True, slots=True)
class HeadingGoal:
    """Turn to ``heading_rad`` at ``rate_radps`` (None: the fastest allowed) in ``direction``."""

    heading_rad: float
    rate_radps: float | None
    direction: int


class YawControl:
    """The active heading goal or region of interest, if any."""

    def __init__(self) -> None:
        self.goal: HeadingGoal | None = None
        self.roi_ned_m: Vec3 | None = None

    def clear(self) -> None:
        self.goal = None
        self.roi_ned_m = None

    @property
    def active(self) -> bool:
        return self.goal is not None or self.roi_ned_m is not None

    def condition_yaw(self, angle_deg: float, rate_dps: float, direction: int, relative: bool,
                      current_rad: float) -> Outcome:
        """MAV_CMD_CONDITION_YAW: turn to a heading (GUIDED and AUTO steer by it); FAILED out of range,
        as ArduCopter answers."""
        if not (math.isfinite(angle_deg) and 0.0 <= angle_deg <= 360.0 and math.isfinite(rate_dps)
                and rate_dps >= 0.0):
            return Outcome(Result.FAILED, f"CONDITION_YAW: angle {angle_deg} deg or rate {rate_dps} deg/s "
                                          "out of range")
        turn = math.radians(angle_deg)
        if relative:
            heading = current_rad + (turn if direction >= 0 else -turn)
        else:
            heading = turn
        rate = math.radians(rate_dps) if rate_dps > 0 else None
        self.goal = HeadingGoal(wrap_pi(heading), rate, 1 if direction > 0 else -1 if direction < 0 else 0)
        self.roi_ned_m = None
        return ACCEPTED

    def set_roi(self, point_ned_m: Vec3 | None) -> Outcome:
        """DO_SET_ROI_LOCATION: look at ``point_ned_m`` (NED from the origin); None (DO_SET_ROI_NONE):
        stop looking."""
        if point_ned_m is not None and not all(math.isfinite(c) for c in point_ned_m):
            return denied("region of interest is not finite")
        self.roi_ned_m = point_ned_m
        if point_ned_m is not None:
            self.goal = None
        return ACCEPTED

    def steer(self, yaw_rad: float, pos_ned_m: Vec3, dt_s: float, max_rate_radps: float) -> float:
        """The heading target after ``dt_s``, moved toward the goal or the region of interest."""
        if self.roi_ned_m is not None:
            dn, de = self.roi_ned_m[0] - pos_ned_m[0], self.roi_ned_m[1] - pos_ned_m[1]
            if math.hypot(dn, de) < ROI_MIN_DISTANCE_M:
                return yaw_rad
            return math.atan2(de, dn)
        g = self.goal
        if g is None:
            return yaw_rad
        error = wrap_pi(g.heading_rad - yaw_rad)
        if g.direction > 0 and error < 0:
            error += TWO_PI
        elif g.direction < 0 and error > 0:
            error -= TWO_PI
        step = min(g.rate_radps or max_rate_radps, max_rate_radps) * dt_s
        if abs(error) <= step:
            return g.heading_rad
        return wrap_pi(yaw_rad + math.copysign(step, error))
