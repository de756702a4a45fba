"""Reading a .tlog back: time series per message type, the vehicle's and the rocket's.

Times are the vehicle's own (``time_boot_ms`` / ``time_usec``, simulated seconds),
so a run at 100x reads like one at real time.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Any

from sitl.mavlink.client import mavutil

ROCKET_SYSID = 101


class FlightLog:
    """Every message of a .tlog, grouped by (system id, type)."""

    def __init__(self, path: str | Path, sysid: int = 1) -> None:
        self.path = Path(path)
        self.sysid = sysid
        self.messages: dict[tuple[int, str], list[Any]] = defaultdict(list)
        conn = mavutil.mavlink_connection(str(self.path), dialect="ardupilotmega")
        try:
            while True:
                m = conn.recv_match()
                if m is None:
                    break
                if m.get_type() != "BAD_DATA":
                    self.messages[(m.get_srcSystem(), m.get_type())].append(m)
        finally:
            conn.close()

    @staticmethod
    def _t(m: Any) -> float:
        if hasattr(m, "time_boot_ms"):
            return m.time_boot_ms / 1000.0
        return m.time_usec / 1e6

    def count(self, mtype: str, sysid: int | None = None) -> int:
        return len(self.messages.get((self.sysid if sysid is None else sysid, mtype), []))

    def series(self, mtype: str, fields: tuple[str, ...], sysid: int | None = None
               ) -> tuple[list[float], dict[str, list[float]]]:
        msgs = self.messages.get((self.sysid if sysid is None else sysid, mtype), [])
        return [self._t(m) for m in msgs], {f: [getattr(m, f) for m in msgs] for f in fields}

    def named(self, name: str) -> tuple[list[float], list[float]]:
        """A NAMED_VALUE_FLOAT series by name."""
        msgs = [m for m in self.messages.get((self.sysid, "NAMED_VALUE_FLOAT"), []) if m.name == name]
        return [self._t(m) for m in msgs], [m.value for m in msgs]

    def rocket_track(self) -> tuple[list[float], list[tuple[float, float, float]]]:
        """The rocket's positions (north, east, down) relative to the vehicle's home."""
        home = self.messages.get((self.sysid, "HOME_POSITION"))
        pos = self.messages.get((ROCKET_SYSID, "GLOBAL_POSITION_INT"), [])
        if not home or not pos:
            return [], []
        from sitl.core.geo import GeoPoint, LocalFrame
        h = home[0]
        frame = LocalFrame(GeoPoint(h.latitude / 1e7, h.longitude / 1e7, h.altitude / 1000.0))
        return ([self._t(m) for m in pos],
                [frame.geodetic_to_ned(GeoPoint(m.lat / 1e7, m.lon / 1e7, m.alt / 1000.0)) for m in pos])
