"""Parameters: PARAM_REQUEST_LIST (paced), PARAM_REQUEST_READ, PARAM_SET (always echoed).

Every owner's parameters (autopilot, launcher, simulator) are served as one set
(:class:`~sitl.core.params.ParamRegistry`).  The set and its index order are
fixed when the vehicle starts (MAVSDK's "parameters invariant").  Each value goes
with its own type (INT8, INT16, INT32 or REAL32, as ArduPilot's AP_Param types),
integers C-cast into the float field, the encoding MAVSDK and QGC expect from ArduPilot
(which, like this vehicle, does not announce it with MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST).  A PARAM_SET
that fails (unknown value range, NaN) is answered with the *current* value and
a STATUSTEXT saying why: nothing changes, nothing is lost.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from sitl.autopilot.events import Severity
from sitl.errors import ParamError
from sitl.mavlink.dialect import MAV
from sitl.mavlink.services.service import (
    ALL,
    REPLY,
    Context,
    Inbound,
    Out,
    Service,
    param_name,
    say,
    targets_us,
)

#: PARAM_VALUEs sent per tick while a list is being streamed (about 1000/s at 1 kHz polling).
PER_TICK = 4


class ParamService(Service):
    """The parameter protocol over the vehicle's parameter registry."""

    def __init__(self) -> None:
        self._queues: dict[tuple[Any, Any], deque[int]] = {}
        self.rejected_sets = 0

    def _value(self, ctx: Context, index: int) -> Any:
        store = ctx.params
        name = store.names[index]
        return MAV.MAVLink_param_value_message(name.encode("ascii"), float(store.get(name)),
                                               store.definition(name).ptype.mav, len(store), index)

    def on_PARAM_REQUEST_LIST(self, inb: Inbound, ctx: Context) -> list[Out]:
        if not targets_us(inb.msg, ctx.sysid):
            return []
        # A repeated request restarts the stream for that peer (MAVProxy repeats until it gets params).
        self._queues[(inb.link, inb.addr)] = deque(range(len(ctx.params)))
        return []

    def on_PARAM_REQUEST_READ(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        store = ctx.params
        if m.param_index >= 0:
            if m.param_index >= len(store):
                return say(Severity.WARNING, f"No parameter with index {m.param_index}")
            return [Out(self._value(ctx, m.param_index), REPLY)]
        name = param_name(m.param_id)
        if name not in store:
            return say(Severity.WARNING, f"Unknown parameter {name!r}")
        return [Out(self._value(ctx, store.index(name)), REPLY)]

    def on_PARAM_SET(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        store = ctx.params
        name = param_name(m.param_id)
        if name not in store:
            self.rejected_sets += 1
            return say(Severity.WARNING, f"Unknown parameter {name!r}")
        out: list[Out] = []
        try:
            store.set(name, m.param_value)
        except ParamError as exc:
            self.rejected_sets += 1
            out += say(Severity.WARNING, f"PARAM_SET refused: {exc}")
        # Always echo the resulting value, to everyone (ArduPilot broadcasts changes); an alias
        # and the parameter it names change together, so both are echoed.
        return [Out(self._value(ctx, store.index(n)), ALL) for n in store.linked(name)] + out

    def tick(self, ctx: Context) -> list[Out]:
        out: list[Out] = []
        for dest, queue in list(self._queues.items()):
            for _ in range(min(PER_TICK, len(queue))):
                out.append(Out(self._value(ctx, queue.popleft()), dest))
            if not queue:
                del self._queues[dest]
        return out
