"""BRAKE: stop as hard as the lean limit allows, then hold where it stopped."""

from __future__ import annotations

import math

from sitl.autopilot.context import FlightContext
from sitl.autopilot.control.position import POS, VEL, NavTarget
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.core.frames import Vec3

#: Below this speed (m/s) the vehicle counts as stopped and holds its position.
STOPPED_MPS = 0.2


class Brake(FlightMode):
    mode_id = ModeId.BRAKE
    armable = True
    allows_launch = True

    def __init__(self) -> None:
        self.hold: Vec3 | None = None

    def enter(self, ctx: FlightContext) -> str | None:
        self.hold = None
        return None

    def update(self, ctx: FlightContext, dt_s: float) -> NavTarget:
        if ctx.recovery_point_ned_m is not None:
            self.hold = ctx.recovery_point_ned_m
        if self.hold is None:
            v = ctx.vel_ned_mps
            if math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) > STOPPED_MPS:
                return NavTarget(VEL, VEL, vel_ned_mps=(0.0, 0.0, 0.0), yaw_rad=ctx.yaw_target_rad)
            self.hold = ctx.pos_ned_m
        return NavTarget(POS, POS, self.hold, yaw_rad=ctx.yaw_target_rad)

    def destination(self, ctx: FlightContext) -> Vec3 | None:
        return self.hold
