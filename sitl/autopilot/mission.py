"""Mission items and the AUTO-mode executor.

Items use MAVLink's numbers for commands and frames (they are the vocabulary of
every mission file), but no MAVLink types: the link layer converts its messages
into :class:`MissionItem`.  Latitude and longitude are degrees, local
coordinates metres.

Seq 0 and home (mavlink_checklist §8.6): ArduPilot-aware ground stations put home
at seq 0 as a NAV_WAYPOINT; MAVSDK's Mission plugin does not.  Seq 0 is taken
as home, stored but not flown, iff it is a NAV_WAYPOINT and its frame is
GLOBAL (0) or GLOBAL_INT (5), or its x and y are both 0; otherwise it is flown
like any item, so MAVSDK missions lose nothing.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sitl.autopilot.control.position import POS, NavTarget
from sitl.autopilot.nav import PathFollower
from sitl.autopilot.params import ParamDef
from sitl.core.frames import Vec3
from sitl.core.geo import GeoPoint

if TYPE_CHECKING:
    from sitl.autopilot.autopilot import Autopilot


class Cmd(enum.IntEnum):
    """Mission commands the executor understands (MAVLink MAV_CMD numbers)."""

    NAV_WAYPOINT = 16
    NAV_LOITER_UNLIM = 17
    NAV_LOITER_TIME = 19
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    DO_JUMP = 177
    DO_CHANGE_SPEED = 178
    LAUNCH = 31010  # MAV_CMD_USER_1: param1 = rocket velocity (m/s)


class Frame(enum.IntEnum):
    """Coordinate frames of mission items (MAVLink MAV_FRAME numbers)."""

    GLOBAL = 0
    LOCAL_NED = 1
    MISSION = 2
    GLOBAL_RELATIVE_ALT = 3
    GLOBAL_INT = 5
    GLOBAL_RELATIVE_ALT_INT = 6
    GLOBAL_TERRAIN_ALT = 10
    GLOBAL_TERRAIN_ALT_INT = 11


AMSL_FRAMES = {Frame.GLOBAL, Frame.GLOBAL_INT}
RELATIVE_FRAMES = {Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_RELATIVE_ALT_INT,
                   Frame.GLOBAL_TERRAIN_ALT, Frame.GLOBAL_TERRAIN_ALT_INT}
SUPPORTED_FRAMES = AMSL_FRAMES | RELATIVE_FRAMES | {Frame.LOCAL_NED, Frame.MISSION}
NAV_COMMANDS = {Cmd.NAV_WAYPOINT, Cmd.NAV_LOITER_UNLIM, Cmd.NAV_LOITER_TIME,
                Cmd.NAV_RETURN_TO_LAUNCH, Cmd.NAV_LAND, Cmd.NAV_TAKEOFF}

PARAMS = (
    ParamDef("WPNAV_RADIUS", 200, 5, 1000, "cm", "Waypoint acceptance radius when an item gives none"),
    ParamDef("LNCH_REC_TMO", 30, 1, 300, "s", "A mission waits this long for recovery after a launch item"),
)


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


def is_home_slot(items: list[MissionItem]) -> bool:
    """Whether seq 0 is home (stored, not flown): the rule of the module docstring."""
    if not items:
        return False
    i0 = items[0]
    return i0.command == Cmd.NAV_WAYPOINT and (i0.frame in (0, 5) or (i0.x == 0.0 and i0.y == 0.0))


def unset(v: float) -> bool:
    """0 or NaN: "not given" (ArduPilot-identity clients send 0, others NaN)."""
    return v == 0.0 or math.isnan(v)


def item_position_ned(item: MissionItem, ap: "Autopilot", default_pos: Vec3) -> Vec3:
    """Where an item's location is, in home-relative NED (lat/lon 0 → ``default_pos``)."""
    frame = item.frame
    if frame == Frame.LOCAL_NED:
        return (item.x, item.y, item.z)
    if frame == Frame.MISSION:
        return default_pos
    if item.x == 0.0 and item.y == 0.0:
        n, e = default_pos[0], default_pos[1]
    else:
        n, e, _ = ap.local.geodetic_to_ned(GeoPoint(item.x, item.y, ap.local.home.alt_m))
    if frame in AMSL_FRAMES:
        down = -(item.z - ap.local.home.alt_m)
    else:
        down = ap.home_ned[2] - item.z
    return (n, e, down)


class MissionExecutor:
    """Runs a mission item by item in AUTO; ``update()`` gives the nav target."""

    def __init__(self) -> None:
        self.items: list[MissionItem] = []
        self.index = 0
        self.finished = False
        self.started = False
        self._jumps_done: dict[int, int] = {}
        self._phase = "start"
        self._path: PathFollower | None = None
        self._hold_until_us = 0
        self._target: Vec3 = (0.0, 0.0, 0.0)
        self._reached_sent = False

    def load(self, items: list[MissionItem]) -> None:
        """A new mission (uploaded); execution restarts at the first flown item."""
        self.items = list(items)
        self.reset()

    def first_index(self) -> int:
        """Index of the first flown item (1 when seq 0 is home)."""
        return 1 if is_home_slot(self.items) else 0

    def reset(self) -> None:
        """Back to the start, counters cleared."""
        self.index = self.first_index()
        self.finished = False
        self.started = False
        self._jumps_done.clear()
        self._phase = "start"

    def set_current(self, seq: int) -> bool:
        """Make ``seq`` the current item (MISSION_SET_CURRENT); False if out of range."""
        if not 0 <= seq < len(self.items):
            return False
        self.index = max(seq, self.first_index()) if seq == 0 else seq
        self.finished = False
        self._phase = "start"
        return True

    def restart_current(self) -> None:
        """Begin the current item afresh next time (after leaving AUTO)."""
        self._phase = "start"

    @property
    def landing(self) -> bool:
        """True while the current item is landing (NAV_LAND, or RTL's descent)."""
        return self._phase in ("land", "rtl")

    def on_landed(self, ap: "Autopilot") -> None:
        """The vehicle touched down in AUTO: a landing item completes the mission."""
        if self.finished or self.index >= len(self.items):
            return
        if self.landing or self.items[self.index].command in (Cmd.NAV_LAND, Cmd.NAV_RETURN_TO_LAUNCH):
            if not self._reached_sent:
                ap.emit_mission_reached(self.items[self.index].seq)
            self.index = len(self.items)
            self.finished = True
            ap.emit_mission_finished()

    @property
    def current_seq(self) -> int:
        """The seq reported as current."""
        return min(self.index, max(len(self.items) - 1, 0))

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        """Advance the mission and return what to fly now."""
        for _ in range(len(self.items) + 1):  # DO items complete instantly; bounded loop
            if self.finished or self.index >= len(self.items):
                if not self.finished:
                    self.finished = True
                    ap.emit_mission_finished()
                return ap.hold_target()
            item = self.items[self.index]
            if self._phase == "start":
                self.started = True
                ap.emit_mission_current(self.index)
                self._reached_sent = False
                done = self._begin(ap, item)
                if done:
                    self._advance(ap, item)
                    continue
            target = self._run(ap, item, dt_s)
            if target is None:
                self._advance(ap, item)
                continue
            return target
        return ap.hold_target()

    def _advance(self, ap: "Autopilot", item: MissionItem) -> None:
        if not self._reached_sent:
            ap.emit_mission_reached(item.seq)
        self.index += 1
        self._phase = "start"

    def _jump(self, ap: "Autopilot", item: MissionItem) -> bool:
        target, repeat = int(item.param1), int(item.param2)
        done = self._jumps_done.get(item.seq, 0)
        if not 0 <= target < len(self.items):
            ap.status(f"Mission: DO_JUMP to {target}: no such item, skipped", 4)
            return True
        if repeat < 0 or done < repeat:
            self._jumps_done[item.seq] = done + 1
            self.index = target
            self._phase = "start"
            return False
        return True

    def _begin(self, ap: "Autopilot", item: MissionItem) -> bool:
        """Start an item; True when it is complete at once (DO commands)."""
        cmd = item.command
        if item.frame not in SUPPORTED_FRAMES and cmd in NAV_COMMANDS:
            ap.status(f"Mission: item {item.seq}: frame {item.frame} not supported, skipped", 4)
            return True
        if cmd == Cmd.DO_CHANGE_SPEED:
            if not unset(item.param2) and item.param2 > 0:
                ap.set_nav_speed(item.param2)
            return True
        if cmd == Cmd.DO_JUMP:
            if self._jump(ap, item):
                return True
            # The jump moved the index: restart there (not "complete", no reached event).
            self._reached_sent = True
            self._phase = "start"
            return False
        if cmd == Cmd.LAUNCH:
            ap.request_launch_from_mission(item)
            self._phase = "launch"
            return False
        pos = ap.position()
        if cmd == Cmd.NAV_TAKEOFF:
            if item.frame in AMSL_FRAMES:
                down = -(item.z - ap.local.home.alt_m)
            else:
                down = ap.home_ned[2] - item.z
            self._target = (pos[0], pos[1], min(down, pos[2] - 1.0) if ap.landed else down)
            ap.begin_takeoff()
        elif cmd == Cmd.NAV_RETURN_TO_LAUNCH:
            ap.rtl.start(ap)
            self._phase = "rtl"
            return False
        elif cmd in (Cmd.NAV_WAYPOINT, Cmd.NAV_LOITER_TIME, Cmd.NAV_LOITER_UNLIM, Cmd.NAV_LAND):
            default = ap.hold_point()
            self._target = item_position_ned(item, ap, default)
            if cmd == Cmd.NAV_LAND:
                self._target = (self._target[0], self._target[1], pos[2])
            elif item.frame != Frame.LOCAL_NED and item.z == 0.0 and item.frame in RELATIVE_FRAMES \
                    and item.x == 0.0 and item.y == 0.0:
                self._target = (self._target[0], self._target[1], default[2])
        else:
            ap.status(f"Mission: item {item.seq}: command {cmd} not supported, skipped", 4)
            return True
        self._path = ap.path_to(self._target)
        self._phase = "approach"
        return False

    def _run(self, ap: "Autopilot", item: MissionItem, dt_s: float) -> NavTarget | None:
        """Continue the current item; None when it is complete."""
        cmd = item.command
        if self._phase == "launch":
            if ap.launch_sequence_done(timeout_s=ap.params.get("LNCH_REC_TMO")):
                return None
            return ap.hold_target()
        if self._phase == "rtl":
            t = ap.rtl.update(ap, dt_s)
            return None if ap.rtl.finished else t
        if self._phase == "land":
            t = ap.lander.update(ap, dt_s)
            return None if ap.lander.finished else t
        assert self._path is not None
        pos, vel = self._path.update(dt_s, ap.position())
        target = NavTarget(POS, POS, pos, vel, yaw_rad=ap.yaw_target)
        if self._phase == "approach":
            radius = item.param2 if cmd == Cmd.NAV_WAYPOINT and not unset(item.param2) and item.param2 > 0 \
                else ap.params.get("WPNAV_RADIUS") / 100.0
            if cmd == Cmd.NAV_TAKEOFF:
                arrived = self._path.done and abs(ap.position()[2] - self._target[2]) < 0.5
            else:
                arrived = self._path.done and ap.distance_to(self._target) <= max(radius, 0.5)
            if not arrived:
                return target
            ap.emit_mission_reached(item.seq)
            self._reached_sent = True
            if cmd == Cmd.NAV_LAND:
                ap.lander.start(ap, self._target)
                self._phase = "land"
                return ap.lander.update(ap, dt_s)
            hold_s = item.param1 if cmd in (Cmd.NAV_WAYPOINT, Cmd.NAV_LOITER_TIME) else 0.0
            if cmd == Cmd.NAV_LOITER_UNLIM:
                self._phase = "loiter_forever"
                return target
            self._hold_until_us = ap.now_us + int(max(0.0, hold_s if math.isfinite(hold_s) else 0.0) * 1e6)
            self._phase = "hold"
        if self._phase == "hold" and ap.now_us >= self._hold_until_us:
            return None
        return target
