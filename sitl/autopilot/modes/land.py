"""LAND: land where the vehicle is (the sequence is :class:`~sitl.autopilot.landing.Lander`)."""

from __future__ import annotations

from sitl.autopilot.context import FlightContext
from sitl.autopilot.control.position import NavTarget
from sitl.autopilot.landing import Lander
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.core.frames import Vec3


class Land(FlightMode):
    mode_id = ModeId.LAND

    def __init__(self) -> None:
        self.lander = Lander()

    def enter(self, ctx: FlightContext) -> str | None:
        self.lander.start(ctx)
        return None

    def update(self, ctx: FlightContext, dt_s: float) -> NavTarget:
        return self.lander.update(ctx, dt_s)

    def is_landing(self, ctx: FlightContext) -> bool:
        return not ctx.landed

    def on_touchdown(self, ctx: FlightContext) -> bool:
        return True

    def destination(self, ctx: FlightContext) -> Vec3 | None:
        return (self.lander.point[0], self.lander.point[1], 0.0)
