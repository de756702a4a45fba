"""The differences from ArduCopter we keep on purpose, each with its reason.

A rule names a category, a key pattern (:func:`fnmatch.fnmatchcase`), the verdicts it
covers and why.  Anything the parity run finds that no rule explains is *unexplained*: CI
fails on it, and it is either fixed or added here with its reason (the README shows this
list).  ArduCopter parameters that a ground station or a client library reads
(:data:`CLIENT_READS`) are never covered by the blanket rule for features we do not model:
each needs a rule of its own.
"""

from __future__ import annotations

from dataclasses import dataclass
from fnmatch import fnmatchcase
from typing import Any

D, O, R = "different", "only_ours", "only_reference"


@dataclass(frozen=True)
class Kept:
    category: str
    pattern: str
    verdicts: tuple[str, ...]
    reason: str


#: Parameters that clients read, and who reads them (a missing one is named in the report).
CLIENT_READS: dict[str, tuple[str, ...]] = {
    **{n: ("QGroundControl setup pages",) for n in (
        "FRAME_CLASS", "FRAME_TYPE", "RCMAP_ROLL", "RCMAP_PITCH", "RCMAP_YAW", "RCMAP_THROTTLE",
        "COMPASS_DEV_ID", "COMPASS_USE", "COMPASS_OFS_X", "COMPASS_OFS_Y", "COMPASS_OFS_Z",
        "COMPASS_DEV_ID2", "COMPASS_USE2", "COMPASS_OFS2_X", "COMPASS_DEV_ID3", "COMPASS_USE3", "COMPASS_OFS3_X",
        "INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z", "INS_USE", "INS_USE2", "INS_USE3",
        "INS_ACC2OFFS_X", "INS_ACC3OFFS_X")},
    **{f"RC{i}_{k}": ("QGroundControl radio page",) for i in range(1, 9) for k in ("MIN", "MAX", "TRIM")},
    **{f"FLTMODE{i}": ("QGroundControl flight modes page", "MAVProxy") for i in range(1, 7)},
    "FLTMODE_CH": ("QGroundControl flight modes page",),
    "RTL_ALT": ("QGroundControl (ArduCopter 4.6 and older)",),
    "RTL_ALT_M": ("MAVSDK 4.1 get_return_to_launch_altitude",),
    "MIS_TAKEOFF_ALT": ("MAVSDK (PX4 only)",),
    "WPNAV_SPEED": ("QGroundControl plan defaults",),
    "SYSID_THISMAV": ("MAVProxy", "QGroundControl"),
    "FENCE_ENABLE": ("QGroundControl geofence page", "MAVProxy fence"),
    "FENCE_TYPE": ("QGroundControl geofence page",),
    "FENCE_ACTION": ("QGroundControl geofence page",),
    "FENCE_ALT_MAX": ("QGroundControl geofence page",),
    "FENCE_RADIUS": ("QGroundControl geofence page",),
    "BATT_CAPACITY": ("QGroundControl battery page",),
    "BATT_MONITOR": ("QGroundControl battery page",),
    "ARMING_CHECK": ("QGroundControl safety page", "MAVProxy"),
    "FS_GCS_ENABLE": ("QGroundControl safety page",),
    "FS_THR_ENABLE": ("QGroundControl safety page",),
    "BATT_FS_LOW_ACT": ("QGroundControl safety page",),
    "LAND_SPEED": ("QGroundControl safety page",),
    "RTL_LOIT_TIME": ("QGroundControl safety page",),
}

KEPT: tuple[Kept, ...] = (
    # --- on purpose: our own features -----------------------------------------------------------
    Kept("params", "LNCH_*", (O,), "the launcher's parameters: ArduCopter has no launcher"),
    Kept("params", "SIM_GUST_*", (O,), "a 1-cosine gust: ArduPilot's SITL has none (its SIM_WIND_* are served "
                                       "under its names and units)"),
    Kept("params", "RTL_ALT_M", (O,), "ArduCopter 4.7 renames RTL_ALT (cm) to RTL_ALT_M (m) and MAVSDK 4.1 reads "
                                      "it, but this 4.7.0-dev build has not renamed it yet: served as an alias"),
    # --- on purpose: what scripts need ---------------------------------------------------------
    Kept("streams", "unasked.*", (O, D), "streams flow from the start (ArduCopter sends nothing until a ground "
                                         "station asks, which scripts and loggers trip over)"),
)


def explain(finding: Any) -> str | None:
    """The reason a non-identical finding is kept, or None."""
    if finding.category == "params" and finding.verdict == R and finding.key not in CLIENT_READS:
        return "an ArduCopter feature this simulator does not model: absent, never served as a dead value"
    for rule in KEPT:
        if rule.category == finding.category and finding.verdict in rule.verdicts \
                and fnmatchcase(finding.key, rule.pattern):
            return rule.reason
    return None
