"""Flight modes, one class per file, and the table that registers them.

A new mode is a :class:`~sitl.autopilot.modes.flight_mode.FlightMode` subclass in a
file of its own and one entry in :data:`MODE_CLASSES`.  Ground stations name
modes by ArduCopter's numbers (:class:`ModeId`).
"""

from __future__ import annotations

from sitl.autopilot.modes import flight_mode as base, loiter
from sitl.autopilot.modes.alt_hold import AltHold
from sitl.autopilot.modes.auto import Auto
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.autopilot.modes.brake import Brake
from sitl.autopilot.modes.guided import Guided
from sitl.autopilot.modes.land import Land
from sitl.autopilot.modes.loiter import Loiter, PosHold
from sitl.autopilot.modes.rtl import Rtl
from sitl.autopilot.modes.stabilize import Stabilize

#: The modes this autopilot flies.
MODE_CLASSES: dict[ModeId, type[FlightMode]] = {
    m.mode_id: m for m in (Stabilize, AltHold, Auto, Guided, Loiter, Rtl, Land, PosHold, Brake)
}

#: Modes the vehicle may be armed in (ArduCopter refuses AUTO, RTL and LAND).
ARMABLE = frozenset(mid for mid, cls in MODE_CLASSES.items() if cls.armable)
#: Modes a launch may be made from (not STABILIZE: no position hold to recover with;
#: not RTL or LAND: the vehicle is on its way down).
LAUNCH_MODES = frozenset(mid for mid, cls in MODE_CLASSES.items() if cls.allows_launch)

PARAMS = base.PARAMS + loiter.PARAMS

__all__ = ["MODE_CLASSES", "ARMABLE", "LAUNCH_MODES", "PARAMS", "FlightMode", "ModeId"]
