"""Mission items, in MAVLink's numbering but without MAVLink types.

Items use MAVLink's numbers for commands and frames (they are the vocabulary of
every mission file); the link layer converts its messages into
:class:`MissionItem` (:mod:`sitl.mavlink.mission_messages`).  Latitude and longitude are
degrees, local coordinates metres.

Seq 0 and home: ArduPilot-aware ground stations put home at seq 0 as a
NAV_WAYPOINT (ArduPilot's mission library keeps seq 0 for home); MAVSDK's
Mission plugin does not.  Seq 0 is taken as home, stored but not flown, iff it
is a NAV_WAYPOINT and its frame is GLOBAL (0) or GLOBAL_INT (5), or its x and y
are both 0; otherwise it is flown like any item, so MAVSDK missions lose nothing.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Sequence

from sitl.core.frames import Vec3
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.core.wire import AMSL_FRAMES, Frame


class Cmd(enum.IntEnum):
    """Mission commands the executor understands (MAVLink MAV_CMD numbers)."""

    NAV_WAYPOINT = 16
    NAV_LOITER_UNLIM = 17
    NAV_LOITER_TIME = 19
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    CONDITION_YAW = 115
    DO_JUMP = 177
    DO_CHANGE_SPEED = 178
    DO_SET_RELAY = 181
    DO_SET_SERVO = 183
    DO_SET_ROI_LOCATION = 195
    DO_SET_ROI_NONE = 197
    DO_SET_ROI = 201
    LAUNCH = 31010  # MAV_CMD_USER_1: param1 = rocket velocity (m/s)


NAV_COMMANDS = frozenset({Cmd.NAV_WAYPOINT, Cmd.NAV_LOITER_UNLIM, Cmd.NAV_LOITER_TIME,
                          Cmd.NAV_RETURN_TO_LAUNCH, Cmd.NAV_LAND, Cmd.NAV_TAKEOFF})


@dataclass(frozen=True, slots=True)
class MissionItem:
    """One mission item (x, y: degrees in global frames, metres in LOCAL_NED)."""

    seq: int
    frame: int
    command: int
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    current: int = 0
    autocontinue: int = 1

    @classmethod
    def from_params(cls, seq: int, frame: int, command: int, params: Sequence[float], current: int = 0,
                    autocontinue: int = 1) -> "MissionItem":
        """An item from its seven numbers in MAVLink's order (param1-4, x, y, z)."""
        if len(params) != 7:
            raise ValueError(f"a mission item has 7 parameters, got {len(params)}")
        p1, p2, p3, p4, x, y, z = (float(v) for v in params)
        return cls(seq, frame, command, p1, p2, p3, p4, x, y, z, current, autocontinue)


def is_home_slot(items: list[MissionItem]) -> bool:
    """Whether seq 0 is home (stored, not flown): the rule of the module docstring."""
    if not items:
        return False
    i0 = items[0]
    return i0.command == Cmd.NAV_WAYPOINT and (i0.frame in AMSL_FRAMES or (i0.x == 0.0 and i0.y == 0.0))


def altitude_down_m(item: MissionItem, local: LocalFrame, home_ned_m: Vec3) -> float:
    """An item's altitude as the NED down coordinate (AMSL frames, or above home)."""
    if item.frame in AMSL_FRAMES:
        return -(item.z - local.home.alt_m)
    return home_ned_m[2] - item.z


def item_position_ned(item: MissionItem, local: LocalFrame, home_ned_m: Vec3, default_pos: Vec3) -> Vec3:
    """Where an item's location is, in home-relative NED (lat/lon 0 → ``default_pos``)."""
    frame = item.frame
    if frame == Frame.LOCAL_NED:
        return (item.x, item.y, item.z)
    if frame == Frame.MISSION:
        return default_pos
    if item.x == 0.0 and item.y == 0.0:
        n, e = default_pos[0], default_pos[1]
    else:
        n, e, _ = local.geodetic_to_ned(GeoPoint(item.x, item.y, local.home.alt_m))
    return (n, e, altitude_down_m(item, local, home_ned_m))
