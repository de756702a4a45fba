"""Rally points: where RTL returns to when one is closer than home (ArduPilot's AP_Rally).

RTL picks the rally point nearest the vehicle, unless it is farther than
``RALLY_LIMIT_KM`` (0: no limit) or, with ``RALLY_INCL_HOME`` 1, home is nearer
still; then it returns home.  RTL flies to it at its cruise height (RTL_ALT, or
higher if it was higher) and lands there as it would at home; the rally
point's own altitude is kept for the ground station, not used.
"""

from __future__ import annotations

import math

from sitl.autopilot.context import ParamReader
from sitl.autopilot.mission.items import MissionItem, altitude_down_m, item_position_ned
from sitl.core.frames import Vec3
from sitl.core.geo import LocalFrame

#: MAV_CMD_NAV_RALLY_POINT
NAV_RALLY_POINT = 5100


def rally_points_ned(items: list[MissionItem], local: LocalFrame, home_ned_m: Vec3) -> list[Vec3]:
    """The rally items as NED points (their altitude above home)."""
    out = []
    for it in items:
        if it.command == NAV_RALLY_POINT:
            n, e, _ = item_position_ned(it, local, home_ned_m, home_ned_m)
            out.append((n, e, altitude_down_m(it, local, home_ned_m)))
    return out


def return_point(pos_ned_m: Vec3, home_ned_m: Vec3, rally_ned_m: list[Vec3], params: ParamReader) -> Vec3 | None:
    """The rally point RTL should go to, or None for home."""
    if not rally_ned_m:
        return None

    def dist(p: Vec3) -> float:
        return math.hypot(p[0] - pos_ned_m[0], p[1] - pos_ned_m[1])

    best = min(rally_ned_m, key=dist)
    limit_m = params.get("RALLY_LIMIT_KM") * 1000.0
    if limit_m > 0 and dist(best) > limit_m:
        return None
    if params.get_int("RALLY_INCL_HOME") == 1 and dist(home_ned_m) < dist(best):
        return None
    return best
