"""Failsafes: loss of the ground station's heartbeat, and a low battery.

Detection is here; the action (RTL, LAND) is the autopilot's.  Time comes in
as an argument.  The GCS monitor runs on the *link* timeline (see
:mod:`sitl.runtime.clock`): a ground station's 1 Hz heartbeat is wall-clock
paced, so at a 100x speed-up a simulated-time timeout would fire between
every two heartbeats.
"""

from __future__ import annotations

from sitl.autopilot.params import ParamDef

PARAMS = (
    ParamDef("FS_GCS_ENABLE", 1, 0, 5, "",
             "GCS heartbeat failsafe: 0 off, 1 RTL, 2 continue the mission in AUTO else RTL, 5 LAND",
             integer=True),
    ParamDef("FS_GCS_TIMEOUT", 5, 2, 120, "s", "Heartbeat silence that triggers the GCS failsafe"),
    ParamDef("BATT_CAPACITY", 10000, 0, 1000000, "mAh", "Battery capacity the monitor assumes"),
    ParamDef("BATT_LOW_VOLT", 21.0, 0, 100, "V", "Low-battery voltage (0: off)"),
    ParamDef("BATT_LOW_MAH", 1500, 0, 1000000, "mAh", "Low-battery remaining capacity (0: off)"),
    ParamDef("BATT_LOW_TIMER", 10, 0, 120, "s", "How long the voltage must stay low to count"),
    ParamDef("BATT_FS_LOW_ACT", 2, 0, 2, "", "Low-battery action: 0 warn, 1 LAND, 2 RTL", integer=True),
    ParamDef("BATT_CRT_VOLT", 19.8, 0, 100, "V", "Critical-battery voltage (0: off)"),
    ParamDef("BATT_CRT_MAH", 500, 0, 1000000, "mAh", "Critical-battery remaining capacity (0: off)"),
    ParamDef("BATT_FS_CRT_ACT", 1, 0, 2, "", "Critical-battery action: 0 warn, 1 LAND, 2 RTL", integer=True),
    ParamDef("BATT_ARM_VOLT", 0, 0, 100, "V", "Minimum voltage to arm (0: off)"),
)


class GcsMonitor:
    """When the last ground-station heartbeat arrived, on the link timeline (µs)."""

    def __init__(self) -> None:
        self.last_us: int | None = None

    def heartbeat(self, link_us: int) -> None:
        """A GCS heartbeat arrived."""
        self.last_us = link_us

    def lost(self, link_us: int, timeout_s: float) -> bool:
        """True once a GCS was seen and then fell silent for ``timeout_s``.

        A vehicle that never heard a GCS (a script, a batch run) never triggers it,
        as in ArduPilot.
        """
        return self.last_us is not None and (link_us - self.last_us) > timeout_s * 1e6


class BatteryMonitor:
    """Low and critical battery, with the voltage debounce of ``BATT_LOW_TIMER``."""

    def __init__(self) -> None:
        self.level = 0  # 0 ok, 1 low, 2 critical (latched)
        self._low_since_us: int | None = None
        self._crit_since_us: int | None = None

    def update(self, now_us: int, voltage_v: float, remaining_mah: float, p) -> int:
        """The battery level now (0 ok, 1 low, 2 critical); it never goes back up."""
        timer_us = p.get("BATT_LOW_TIMER") * 1e6

        def debounced(threshold: float, since: int | None) -> tuple[bool, int | None]:
            if threshold <= 0.0 or voltage_v >= threshold:
                return False, None
            since = now_us if since is None else since
            return now_us - since >= timer_us, since

        crit_v, self._crit_since_us = debounced(p.get("BATT_CRT_VOLT"), self._crit_since_us)
        low_v, self._low_since_us = debounced(p.get("BATT_LOW_VOLT"), self._low_since_us)
        crit_mah = p.get("BATT_CRT_MAH") > 0 and remaining_mah < p.get("BATT_CRT_MAH")
        low_mah = p.get("BATT_LOW_MAH") > 0 and remaining_mah < p.get("BATT_LOW_MAH")
        level = 2 if (crit_v or crit_mah) else 1 if (low_v or low_mah) else 0
        self.level = max(self.level, level)
        return self.level
