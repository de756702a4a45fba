"""GUIDED: go where told: a takeoff, a position (a straight line), or a velocity."""

from __future__ import annotations

from sitl.autopilot.context import FlightContext
from sitl.autopilot.control.position import POS, VEL, NavTarget
from sitl.autopilot.modes.flight_mode import FlightMode, ModeId
from sitl.autopilot.nav import PathFollower
from sitl.core.frames import Vec3


class Guided(FlightMode):
    mode_id = ModeId.GUIDED
    armable = True
    allows_launch = True
    #: a velocity setpoint lasts this long unless renewed (ArduCopter's guided timeout)
    VELOCITY_TIMEOUT_S = 3.0

    def __init__(self) -> None:
        self.path: PathFollower | None = None
        self.hold: Vec3 = (0.0, 0.0, 0.0)
        self.velocity: Vec3 | None = None
        self.velocity_until_us = 0

    def enter(self, ctx: FlightContext) -> str | None:
        self.path = None
        self.hold = ctx.stopping_point()
        self.velocity = None
        self.velocity_until_us = 0
        return None

    def goto(self, ctx: FlightContext, target: Vec3, speed_mps: float | None = None) -> None:
        """Fly a straight line to ``target`` (NED) and hold there."""
        self.velocity = None
        self.path = ctx.path_to(target, speed_mps)
        self.hold = target

    def holding(self, target: Vec3) -> bool:
        """True when ``target`` is the point this mode is going to (or holding)."""
        return self.hold == target

    def set_velocity(self, ctx: FlightContext, vel_ned_mps: Vec3) -> None:
        """Fly at ``vel_ned_mps`` until the next setpoint or for 3 s (then stop)."""
        self.path = None
        self.velocity = vel_ned_mps
        self.velocity_until_us = ctx.now_us + int(self.VELOCITY_TIMEOUT_S * 1e6)

    def set_speed(self, ctx: FlightContext, speed_mps: float) -> None:
        if self.path is not None:
            self.path.set_speed(speed_mps)

    def update(self, ctx: FlightContext, dt_s: float) -> NavTarget:
        rp = ctx.recovery_point_ned_m
        if rp is not None and self.hold != rp:
            self.goto(ctx, rp)
        if self.velocity is not None:
            if ctx.now_us < self.velocity_until_us:
                return NavTarget(VEL, VEL, ctx.pos_ned_m, self.velocity, yaw_rad=ctx.yaw_target_rad)
            self.velocity = None
            self.hold = ctx.stopping_point()
        if self.path is not None:
            pos, vel = self.path.update(dt_s, ctx.pos_ned_m)
            return NavTarget(POS, POS, pos, vel, yaw_rad=ctx.yaw_target_rad)
        return NavTarget(POS, POS, self.hold, yaw_rad=ctx.yaw_target_rad)

    def destination(self, ctx: FlightContext) -> Vec3 | None:
        return None if self.velocity is not None else self.hold
