"""RTL: return to launch (the sequence is :class:`~sitl.autopilot.return_home.ReturnToLaunch`)."""

from __future__ import annotations

from sitl.autopilot.context import FlightContext
from sitl.autopilot.control.position import NavTarget
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.autopilot.return_home import ReturnToLaunch
from sitl.core.frames import Vec3


class Rtl(FlightMode):
    mode_id = ModeId.RTL

    def __init__(self) -> None:
        self.sequence = ReturnToLaunch()

    def enter(self, ctx: FlightContext) -> str | None:
        if ctx.landed:
            return "landed"
        self.sequence.start(ctx)
        return None

    def update(self, ctx: FlightContext, dt_s: float) -> NavTarget:
        return self.sequence.update(ctx, dt_s)

    def is_landing(self, ctx: FlightContext) -> bool:
        return not ctx.landed and self.sequence.landing

    def on_touchdown(self, ctx: FlightContext) -> bool:
        return True

    def destination(self, ctx: FlightContext) -> Vec3 | None:
        return self.sequence.destination
