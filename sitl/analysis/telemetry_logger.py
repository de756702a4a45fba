"""Record a live link: a .tlog of everything received and CSV files per topic.

CSV files (one row per message, the vehicle's simulated time first):

* ``attitude.csv``       time_s, roll_deg, pitch_deg, yaw_deg, p, q, r (rad/s)
* ``position.csv``       time_s, north_m, east_m, down_m, vn, ve, vd (m/s)   (LOCAL_POSITION_NED)
* ``global.csv``         time_s, lat_deg, lon_deg, alt_amsl_m, rel_alt_m     (GLOBAL_POSITION_INT)
* ``energy.csv``         time_s, name, value   (E_KIN, E_POT, E_ROT, E_TOT in J; E_SPEC in J/kg)
* ``launch_report.csv``  time_s, name, value   (LR_*)
* ``rocket.csv``         time_s, lat_deg, lon_deg, alt_amsl_m, vn, ve, vd     (system 101)
* ``statustext.csv``     time_s, severity, text
"""

from __future__ import annotations

import csv
import math
import struct
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from sitl.mavlink.client import VehicleClient

ROCKET_SYSID = 101
FILES = ("attitude", "position", "global", "energy", "launch_report", "rocket", "statustext")
HEADERS = {
    "attitude": ["time_s", "roll_deg", "pitch_deg", "yaw_deg", "p_radps", "q_radps", "r_radps"],
    "position": ["time_s", "north_m", "east_m", "down_m", "vn_mps", "ve_mps", "vd_mps"],
    "global": ["time_s", "lat_deg", "lon_deg", "alt_amsl_m", "rel_alt_m"],
    "energy": ["time_s", "name", "value"],
    "launch_report": ["time_s", "name", "value"],
    "rocket": ["time_s", "lat_deg", "lon_deg", "alt_amsl_m", "vn_mps", "ve_mps", "vd_mps"],
    "statustext": ["time_s", "severity", "text"],
}


@dataclass
class LogSummary:
    messages: int = 0
    by_type: dict[str, int] = field(default_factory=dict)
    rows: dict[str, int] = field(default_factory=dict)
    first_s: float | None = None
    last_s: float | None = None
    wall_s: float = 0.0


class TelemetryLogger:
    """Writes the CSVs of the module docstring from a client's messages."""

    def __init__(self, client: VehicleClient, out_dir: Path, tlog: Path | None) -> None:
        self.client = client
        out_dir.mkdir(parents=True, exist_ok=True)
        # Written here, not by pymavlink: its UDP connection does not log what it receives.
        self._tlog = open(tlog, "wb") if tlog is not None else None  # noqa: SIM115 - open for the logger's life, closed by its close()
        self._files = {n: open(out_dir / f"{n}.csv", "w", newline="") for n in FILES}  # noqa: SIM115 - open for the logger's life, closed by its close()
        self._writers = {n: csv.writer(f) for n, f in self._files.items()}
        for n, w in self._writers.items():
            w.writerow(HEADERS[n])
        self.summary = LogSummary(rows={n: 0 for n in FILES})
        self.state: dict[str, Any] = {}

    def _row(self, name: str, row: list[Any]) -> None:
        self._writers[name].writerow(row)
        self.summary.rows[name] += 1

    def handle(self, m: Any) -> None:
        s = self.summary
        if self._tlog is not None:
            self._tlog.write(struct.pack(">Q", int(time.time() * 1e6) & ~3) + bytes(m.get_msgbuf()))
        kind = m.get_type()
        s.messages += 1
        s.by_type[kind] = s.by_type.get(kind, 0) + 1
        t = m.time_boot_ms / 1000.0 if hasattr(m, "time_boot_ms") else None
        if t is not None and m.get_srcSystem() == self.client.target_system:
            s.first_s = t if s.first_s is None else s.first_s
            s.last_s = t
        src = m.get_srcSystem()
        if src == ROCKET_SYSID:
            if kind == "GLOBAL_POSITION_INT":
                self._row("rocket", [t, m.lat / 1e7, m.lon / 1e7, m.alt / 1000, m.vx / 100, m.vy / 100, m.vz / 100])
            return
        if src != self.client.target_system:
            return
        if kind == "ATTITUDE":
            self._row("attitude", [t, math.degrees(m.roll), math.degrees(m.pitch), math.degrees(m.yaw),
                                   m.rollspeed, m.pitchspeed, m.yawspeed])
        elif kind == "LOCAL_POSITION_NED":
            self._row("position", [t, m.x, m.y, m.z, m.vx, m.vy, m.vz])
            self.state["alt"], self.state["speed"] = -m.z, math.sqrt(m.vx ** 2 + m.vy ** 2 + m.vz ** 2)
        elif kind == "GLOBAL_POSITION_INT":
            self._row("global", [t, m.lat / 1e7, m.lon / 1e7, m.alt / 1000, m.relative_alt / 1000])
        elif kind == "NAMED_VALUE_FLOAT":
            target = "launch_report" if m.name.startswith("LR_") else "energy"
            self._row(target, [t, m.name, m.value])
            if m.name == "E_TOT":
                self.state["energy"] = m.value
        elif kind == "STATUSTEXT":
            self._row("statustext", [None, m.severity, m.text])
        elif kind == "HEARTBEAT":
            from sitl.mavlink.client import mavutil
            self.state["mode"] = mavutil.mode_mapping_acm.get(m.custom_mode, str(m.custom_mode))
            self.state["armed"] = bool(m.base_mode & 128)

    def run(self, duration_s: float | None, status: Callable[[str], None] | None = None,
            should_stop: Callable[[], bool] = lambda: False) -> LogSummary:
        t0 = last = time.monotonic()
        count_at_last = 0
        try:
            while not should_stop() and (duration_s is None or time.monotonic() - t0 < duration_s):
                m = self.client.conn.recv_match(blocking=True, timeout=0.2)
                if m is not None and m.get_type() != "BAD_DATA":
                    self.handle(m)
                now = time.monotonic()
                if status is not None and now - last >= 0.5:
                    rate = (self.summary.messages - count_at_last) / (now - last)
                    count_at_last, last = self.summary.messages, now
                    st = self.state
                    status(f"{st.get('mode', '?'):>9} {'ARMED' if st.get('armed') else 'disarmed':>8}  "
                           f"alt {st.get('alt', 0.0):7.2f} m  speed {st.get('speed', 0.0):6.2f} m/s  "
                           f"E {st.get('energy', 0.0):9.1f} J  {rate:6.0f} msg/s")
        finally:
            self.summary.wall_s = time.monotonic() - t0
            for f in self._files.values():
                f.close()
            if self._tlog is not None:
                self._tlog.close()
        return self.summary
