"""The rocket as its own MAVLink system: its HEARTBEAT and where it is.

Shared by the rocket's service on our own vehicle link (:mod:`sitl.mavlink.services.rocket_system`)
and by the side link beside ArduPilot (:mod:`sitl.mavlink.side_link`).
"""

from __future__ import annotations

import math
from typing import Any

from sitl.core.frames import Vec3
from sitl.core.geo import LocalFrame
from sitl.mavlink.dialect import MAV, MAV_TYPE_ROCKET
from sitl.mavlink.encoders.fields import heading_cdeg, i16, i32


def rocket_heartbeat(in_flight: bool) -> Any:
    """``MAV_TYPE_ROCKET`` / ``MAV_AUTOPILOT_GENERIC``: ACTIVE in flight, STANDBY otherwise."""
    return MAV.MAVLink_heartbeat_message(MAV_TYPE_ROCKET, MAV.MAV_AUTOPILOT_GENERIC, 0, 0,
                                         MAV.MAV_STATE_ACTIVE if in_flight else MAV.MAV_STATE_STANDBY, 3)


def rocket_heading_cdeg(vel_ned_mps: Vec3) -> int:
    """The rocket's heading: the direction it moves in (centidegrees)."""
    return heading_cdeg(math.atan2(vel_ned_mps[1], vel_ned_mps[0]))


def rocket_position(time_boot_ms: int, local: LocalFrame, pos_ned_m: Vec3, vel_ned_mps: Vec3,
                    relative_alt_m: float) -> Any:
    """GLOBAL_POSITION_INT for the rocket at ``pos_ned_m`` (from home) moving at ``vel_ned_mps``."""
    g = local.ned_to_geodetic(pos_ned_m)
    v = vel_ned_mps
    return MAV.MAVLink_global_position_int_message(
        time_boot_ms, i32(g.lat_deg * 1e7), i32(g.lon_deg * 1e7), i32(g.alt_m * 1000), i32(relative_alt_m * 1000),
        i16(v[0] * 100), i16(v[1] * 100), i16(v[2] * 100), rocket_heading_cdeg(v))
