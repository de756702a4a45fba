"""AUTO: fly the mission (the executor is :mod:`sitl.autopilot.mission.executor`)."""

from __future__ import annotations

from sitl.autopilot.context import FlightContext
from sitl.autopilot.control.position import NavTarget
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.core.frames import Vec3


class Auto(FlightMode):
    mode_id = ModeId.AUTO
    allows_launch = True

    def enter(self, ctx: FlightContext) -> str | None:
        if not ctx.mission.ready():
            return "no mission loaded"
        if ctx.mission.finished:
            ctx.mission.reset()
        return None

    def update(self, ctx: FlightContext, dt_s: float) -> NavTarget:
        return ctx.mission.update(ctx, dt_s)

    def is_landing(self, ctx: FlightContext) -> bool:
        return ctx.mission.landing

    def on_touchdown(self, ctx: FlightContext) -> bool:
        ctx.mission.on_landed(ctx)
        return True

    def set_speed(self, ctx: FlightContext, speed_mps: float) -> None:
        ctx.mission.set_speed(speed_mps)

    def destination(self, ctx: FlightContext) -> Vec3 | None:
        return ctx.mission.destination
