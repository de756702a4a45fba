"""The rocket as its own MAVLink system, so a ground station draws it.

After a launch the rocket speaks as system ``vehicle sysid + 100`` (101 for
instance 0), component 1, ``MAV_TYPE_ROCKET`` with ``MAV_AUTOPILOT_GENERIC``:
a HEARTBEAT at 1 Hz, GLOBAL_POSITION_INT and VFR_HUD (its speed) at 10 Hz (simulated time) until it
hits the ground, then one last position at the impact point.  A scenario
reset (which reloads the rocket) ends it.
"""

from __future__ import annotations

import math

from sitl.mavlink.dialect import MAV, ROCKET_SYSID_OFFSET
from sitl.mavlink.encoders.rocket_messages import (
    rocket_heading_cdeg,
    rocket_heartbeat,
    rocket_position,
)
from sitl.mavlink.services.service import Context, Out, Service

POSITION_PERIOD_US = 100_000
HEARTBEAT_PERIOD_US = 1_000_000


class RocketService(Service):
    """Speaks for the rocket while it flies."""

    def __init__(self) -> None:
        self._launch: object | None = None
        self._next_pos_us = 0
        self._next_hb_us = 0
        self._done = False

    def next_due_us(self) -> int | None:
        """When (simulated µs) the rocket next speaks while it flies (None: it does not)."""
        if self._launch is None or self._done:
            return None
        return min(self._next_pos_us, self._next_hb_us)

    def tick(self, ctx: Context) -> list[Out]:
        rocket, launch = ctx.launcher.rocket, ctx.launcher.report
        if rocket is None or launch is None:
            self._launch = None
            return []
        if launch is not self._launch:  # a new launch: start speaking
            self._launch, self._done = launch, False
            self._next_pos_us = self._next_hb_us = ctx.sim_us
        if self._done:
            return []
        sysid = ctx.sysid + ROCKET_SYSID_OFFSET
        out = []
        if ctx.sim_us >= self._next_hb_us:
            self._next_hb_us = ctx.sim_us + HEARTBEAT_PERIOD_US
            out.append(Out(rocket_heartbeat(rocket.in_flight), sysid=sysid))
        if ctx.sim_us >= self._next_pos_us or not rocket.in_flight:
            self._next_pos_us = ctx.sim_us + POSITION_PERIOD_US
            veh = ctx.vehicle
            v = rocket.vel_ned_mps if rocket.in_flight else (0.0, 0.0, 0.0)
            speed = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2)
            alt_amsl = veh.local.ned_to_geodetic(rocket.pos_ned_m).alt_m
            # VFR_HUD for its speed: airspeed and groundspeed (m/s), heading, altitude AMSL, climb.
            out.append(Out(MAV.MAVLink_vfr_hud_message(speed, math.hypot(v[0], v[1]), rocket_heading_cdeg(v) // 100,
                                                       0, alt_amsl, -v[2]), sysid=sysid))
            out.append(Out(rocket_position(ctx.time_boot_ms, veh.local, rocket.pos_ned_m, v,
                                           -rocket.pos_ned_m[2] + veh.home_ned_m[2]), sysid=sysid))
        if not rocket.in_flight:
            self._done = True
        return out
