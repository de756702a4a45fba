"""Fly a mission file through the link: upload, arm, AUTO, watch, wait for landing.

Used by ``tools/run_mission.py`` and the end-to-end tests.  Progress comes from
MISSION_CURRENT / MISSION_ITEM_REACHED, the launch report from the
``LR_*`` NAMED_VALUE_FLOATs, and the end from the heartbeat's armed flag
once the vehicle has flown.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from sitl.autopilot.mission.files import load_mission_file
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.mavlink.client import ClientError, VehicleClient, mission_items_to_messages
from sitl.mavlink.dialect import MAV


@dataclass
class MissionReport:
    """How a mission went (the JSON of tools/run_mission.py)."""

    completed: bool = False
    reason: str = ""
    items_reached: list[int] = field(default_factory=list)
    launch: dict[str, float] | None = None
    landed_distance_from_home_m: float | None = None
    sim_s: float = 0.0
    wall_s: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        return {"completed": self.completed, "reason": self.reason, "items_reached": self.items_reached,
                "launch": self.launch, "landed_distance_from_home_m": self.landed_distance_from_home_m,
                "sim_s": round(self.sim_s, 3), "wall_s": round(self.wall_s, 3)}


def run_mission(client: VehicleClient, path: str, timeout_s: float = 300.0,
                say: Callable[[str], None] = lambda s: None) -> MissionReport:
    """Upload and fly ``path``; never raises for the mission's failure, reports it."""
    rep = MissionReport()
    t0 = time.monotonic()
    items = load_mission_file(path)
    result = client.upload_mission(mission_items_to_messages(items))
    if result != MAV.MAV_MISSION_ACCEPTED:
        rep.reason = f"upload refused (MAV_MISSION_RESULT {result})"
        return rep
    say(f"uploaded {len(items)} items")
    for fn, what in ([(lambda: client.set_mode("GUIDED"), "GUIDED"),
                                        (client.arm, "arm"),
                                        (lambda: client.set_mode("AUTO"), "AUTO"),
                                        (lambda: client.command(MAV.MAV_CMD_MISSION_START), "MISSION_START")]):
        r = fn()
        if r != MAV.MAV_RESULT_ACCEPTED:
            rep.reason = f"{what} refused (MAV_RESULT {r})"
            return rep
    say("armed, AUTO, mission started")
    # The simulated time at the start: everything older in the socket buffer is history.
    client.command(MAV.MAV_CMD_REQUEST_MESSAGE, MAV.MAVLINK_MSG_ID_SYSTEM_TIME)
    st = client.recv("SYSTEM_TIME", 5.0)
    t_start = st.time_boot_ms if st is not None else 0
    home = client.recv("HOME_POSITION", 5.0)
    if home is None:
        client.command(MAV.MAV_CMD_GET_HOME_POSITION)
        home = client.recv("HOME_POSITION", 5.0)
    t_last = None
    last_pos = None
    launch: dict[str, float] = {}
    flew = False
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        m = client.recv(None, 1.0)
        if m is None:
            continue
        kind = m.get_type()
        if hasattr(m, "time_boot_ms"):
            if m.time_boot_ms < t_start:
                continue
            t_last = m.time_boot_ms
        if kind == "MISSION_ITEM_REACHED":
            if m.seq not in rep.items_reached:
                rep.items_reached.append(m.seq)
                say(f"reached item {m.seq}")
        elif kind == "STATUSTEXT":
            say(f"vehicle: {m.text}")
            if m.text.startswith("Crash"):
                rep.reason = f"crash: {m.text}"
                break
        elif kind == "NAMED_VALUE_FLOAT" and m.name.startswith("LR_"):
            launch[m.name] = m.value
            if m.name == "LR_DONE" and m.value == 1.0:
                say("launch report: " + ", ".join(f"{k}={v:.3g}" for k, v in sorted(launch.items())))
        elif kind == "GLOBAL_POSITION_INT":
            last_pos = m
            flew = flew or m.relative_alt > 1000
        elif kind == "HEARTBEAT" and flew and not m.base_mode & MAV.MAV_MODE_FLAG_SAFETY_ARMED:
            rep.completed = True
            break
    else:
        rep.reason = f"timed out after {timeout_s:g} s"
    if rep.completed:
        rep.reason = "landed and disarmed"
    rep.launch = launch or None
    if last_pos is not None and home is not None:
        frame = LocalFrame(GeoPoint(home.latitude / 1e7, home.longitude / 1e7, home.altitude / 1e3))
        n, e, _ = frame.geodetic_to_ned(GeoPoint(last_pos.lat / 1e7, last_pos.lon / 1e7, home.altitude / 1e3))
        rep.landed_distance_from_home_m = math.hypot(n, e)
    rep.sim_s = (t_last - t_start) / 1000.0 if t_last is not None else 0.0
    rep.wall_s = time.monotonic() - t0
    return rep


__all__ = ["run_mission", "MissionReport", "ClientError"]
