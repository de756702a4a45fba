"""HEARTBEAT out at 1 Hz on every link; ground-station heartbeats in, for the failsafe.

Fields, as ArduCopter fills them: QUADROTOR, ARDUPILOTMEGA, ``base_mode`` =
CUSTOM_MODE_ENABLED | STABILIZE | MANUAL_INPUT (| GUIDED in the navigating modes, + SAFETY_ARMED when
armed), ``custom_mode`` = the
ArduCopter mode number, ``system_status`` STANDBY on the ground and ACTIVE in
the air (QGC decides "flying" from it), CRITICAL during a failsafe, EMERGENCY
once the physics has stopped.
"""

from __future__ import annotations

from typing import Any

from sitl.autopilot.modes import ModeId
from sitl.mavlink.dialect import MAV, MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_TYPE_QUADROTOR
from sitl.mavlink.services.service import Context, Inbound, Out, Service

PERIOD_US = 1_000_000
#: the modes in which ArduCopter sets MAV_MODE_FLAG_GUIDED_ENABLED (of those flown here)
GUIDED_FLAG_MODES = frozenset({ModeId.AUTO, ModeId.RTL, ModeId.LOITER, ModeId.GUIDED, ModeId.POSHOLD, ModeId.BRAKE})


def heartbeat_message(ctx: Context) -> Any:
    """The vehicle's HEARTBEAT now."""
    v = ctx.vehicle
    armed = v.armed
    # As ArduCopter's GCS_MAVLINK_Copter::base_mode: STABILIZE, MANUAL_INPUT and CUSTOM_MODE always,
    # GUIDED in the modes that navigate (81 in STABILIZE, 89 in GUIDED; + 128 armed: measured).
    base = (MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MAV.MAV_MODE_FLAG_STABILIZE_ENABLED
            | MAV.MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
            | (MAV.MAV_MODE_FLAG_GUIDED_ENABLED if v.mode_id in GUIDED_FLAG_MODES else 0)
            | (MAV.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0))
    if not v.running:
        status = MAV.MAV_STATE_EMERGENCY
    elif v.failsafe_active and armed:
        status = MAV.MAV_STATE_CRITICAL
    elif armed and not v.landed:
        status = MAV.MAV_STATE_ACTIVE
    else:
        status = MAV.MAV_STATE_STANDBY
    mode = int(v.mode_id)
    return MAV.MAVLink_heartbeat_message(MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_ARDUPILOTMEGA, base, mode, status, 3)


class HeartbeatService(Service):
    """Sends our heartbeat, watches the ground station's."""

    def __init__(self) -> None:
        self._next_us: int | None = None
        self.gcs_heartbeats = 0

    def on_HEARTBEAT(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        # A ground station (QGC, MAVProxy, MAVSDK): type GCS, or autopilot INVALID.
        if m.type == MAV.MAV_TYPE_GCS or m.autopilot == MAV.MAV_AUTOPILOT_INVALID:
            self.gcs_heartbeats += 1
            ctx.commands.on_gcs_heartbeat(ctx.link_us)
        return []

    def tick(self, ctx: Context) -> list[Out]:
        # The GCS failsafe watches the link timeline (a ground station's heartbeat comes once a
        # wall second at any speed-up); our own heartbeat is 1 Hz of simulated time, as
        # ArduCopter's scheduler sends it (measured: 10 a wall second at --speedup 10).
        ctx.commands.check_gcs(ctx.link_us)
        if self._next_us is not None and self._next_us - PERIOD_US <= ctx.sim_us < self._next_us:
            return []
        self._next_us = ctx.sim_us + PERIOD_US if self._next_us is None or ctx.sim_us < self._next_us - PERIOD_US \
            else max(self._next_us + PERIOD_US, ctx.sim_us)
        return [Out(heartbeat_message(ctx))]
