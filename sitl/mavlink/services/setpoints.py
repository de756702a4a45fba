"""Setpoints and sticks: SET_POSITION_TARGET_LOCAL_NED / _GLOBAL_INT, MANUAL_CONTROL.

Setpoints act in GUIDED only (as in ArduCopter); there is no acknowledgement in
the protocol, so a refused or malformed setpoint is explained once a second
on STATUSTEXT.  ``type_mask`` bits: 0x7 ignore position, 0x38 ignore velocity,
0x400 ignore yaw.  Frames: LOCAL_NED (1), LOCAL_OFFSET_NED (7, relative to the
vehicle), BODY_NED (8, velocity in the heading frame), BODY_OFFSET_NED (9);
global frames 0/5 (AMSL) and 3/6 (relative).

MANUAL_CONTROL (x = pitch, + forward; y = roll; z = throttle 0..1000; r = yaw;
each ±1000) and RC_CHANNELS_OVERRIDE (channel PWM) move the pilot's sticks
for STABILIZE, ALT_HOLD, LOITER and POSHOLD, as ArduPilot maps them onto its
RC channels (:mod:`sitl.autopilot.rc_input`); without a new one for
``RC_OVERRIDE_TIME`` a channel returns to neutral.
"""

from __future__ import annotations

import math

from sitl.autopilot.events import Severity
from sitl.core.geo import GeoPoint
from sitl.core.wire import AMSL_FRAMES, Frame
from sitl.mavlink.dialect import MAV
from sitl.mavlink.services.service import Context, Inbound, Out, Service, say, targets_us

IGNORE_POS, IGNORE_VEL, IGNORE_YAW = 0x7, 0x38, 0x400
COMPLAINT_PERIOD_US = 1_000_000


class GuidedService(Service):
    """Guided setpoints and the pilot's sticks."""

    def __init__(self) -> None:
        self._complained_us = -COMPLAINT_PERIOD_US
        self.ignored = 0

    def _complain(self, ctx: Context, why: str) -> list[Out]:
        self.ignored += 1
        if ctx.link_us - self._complained_us < COMPLAINT_PERIOD_US:
            return []
        self._complained_us = ctx.link_us
        return say(Severity.WARNING, f"Setpoint ignored: {why}")

    def _apply(self, ctx: Context, mask: int, pos: tuple[float, float, float] | None,
               vel: tuple[float, float, float], yaw: float) -> list[Out]:
        cmd = ctx.commands
        yaw_cmd = None if mask & IGNORE_YAW else yaw
        if yaw_cmd is not None and not math.isfinite(yaw_cmd):
            return self._complain(ctx, "yaw not finite")
        if pos is not None:
            out = cmd.goto(pos, None, yaw_cmd)
        elif not mask & IGNORE_VEL:
            out = cmd.set_velocity(vel, yaw_cmd)
        else:
            return self._complain(ctx, "neither position nor velocity given")
        return [] if out.ok else self._complain(ctx, out.reason)

    def on_SET_POSITION_TARGET_LOCAL_NED(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        veh = ctx.vehicle
        here = veh.state.pos_ned_m
        yaw = veh.yaw_target_rad
        frame = m.coordinate_frame
        c, s = math.cos(yaw), math.sin(yaw)
        pos = None
        vel = (m.vx, m.vy, m.vz)
        if frame in (MAV.MAV_FRAME_BODY_NED, MAV.MAV_FRAME_BODY_OFFSET_NED):
            vel = (m.vx * c - m.vy * s, m.vx * s + m.vy * c, m.vz)
        if not m.type_mask & IGNORE_POS:
            if frame == MAV.MAV_FRAME_LOCAL_NED:
                pos = (m.x, m.y, m.z)
            elif frame == MAV.MAV_FRAME_LOCAL_OFFSET_NED:
                pos = (here[0] + m.x, here[1] + m.y, here[2] + m.z)
            elif frame == MAV.MAV_FRAME_BODY_OFFSET_NED:
                pos = (here[0] + m.x * c - m.y * s, here[1] + m.x * s + m.y * c, here[2] + m.z)
            else:
                return self._complain(ctx, f"frame {frame} not supported")
            if not all(math.isfinite(v) for v in pos):
                return self._complain(ctx, "position not finite")
        elif not all(math.isfinite(v) for v in vel):
            return self._complain(ctx, "velocity not finite")
        return self._apply(ctx, m.type_mask, pos, vel, m.yaw)

    def on_SET_POSITION_TARGET_GLOBAL_INT(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        veh = ctx.vehicle
        pos = None
        if not m.type_mask & IGNORE_POS:
            lat, lon = m.lat_int / 1e7, m.lon_int / 1e7
            if not (abs(lat) <= 90 and abs(lon) <= 180 and math.isfinite(m.alt)):
                return self._complain(ctx, "position not valid")
            n, e, _ = veh.local.geodetic_to_ned(GeoPoint(lat, lon, veh.local.home.alt_m))
            if m.coordinate_frame in AMSL_FRAMES:
                down = -(m.alt - veh.local.home.alt_m)
            elif m.coordinate_frame in (Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_RELATIVE_ALT_INT):
                down = veh.home_ned_m[2] - m.alt
            else:
                return self._complain(ctx, f"frame {m.coordinate_frame} not supported")
            pos = (n, e, down)
        vel = (m.vx, m.vy, m.vz)
        if pos is None and not all(math.isfinite(v) for v in vel):
            return self._complain(ctx, "velocity not finite")
        return self._apply(ctx, m.type_mask, pos, vel, m.yaw)

    def on_MANUAL_CONTROL(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if m.target not in (0, ctx.sysid):
            return []
        ctx.commands.manual_control(m.x, m.y, m.z, m.r, ctx.link_us)
        return []

    def on_RC_CHANNELS_OVERRIDE(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        ctx.commands.rc_override([getattr(m, f"chan{i}_raw") for i in range(1, 19)], ctx.link_us)
        return []

    def tick(self, ctx: Context) -> list[Out]:
        ctx.commands.check_rc(ctx.link_us)
        return []
