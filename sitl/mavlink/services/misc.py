"""Small protocols: TIMESYNC and PING.

* TIMESYNC with ``tc1 == 0`` is answered with ``tc1`` = our time (ns, simulated)
  and ``ts1`` echoed (mavlink devguide, services/timesync);
* PING with ``target_system == 0`` is answered to its sender.
"""

from __future__ import annotations

from sitl.mavlink.dialect import MAV
from sitl.mavlink.services.service import REPLY, Context, Inbound, Out, Service


class MiscService(Service):
    """TIMESYNC and PING."""

    def on_TIMESYNC(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if m.tc1 != 0:
            return []  # an answer to someone else's request
        return [Out(MAV.MAVLink_timesync_message(ctx.sim_us * 1000, m.ts1), REPLY)]

    def on_PING(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if m.target_system != 0:
            return []
        return [Out(MAV.MAVLink_ping_message(m.time_usec, m.seq, inb.src_system, inb.src_component), REPLY)]
