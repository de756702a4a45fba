"""What every service shares: the inbound message, the outbound one, the context.

A service is a small state machine for one MAVLink protocol.  Its handlers are
named after the packet they handle (``on_MISSION_COUNT``) and, like its
``tick``, *return* the messages it wants sent as :class:`Out` records; the
router sends them.  A peer's bad input is answered with the protocol's result
code, never an exception.  What a service may use of the vehicle is in its
:class:`Context`: the vehicle's ports (:mod:`sitl.runtime.ports`), our
identity, the clocks and the links.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sitl.mavlink.dialect import MAV

if TYPE_CHECKING:
    from sitl.autopilot.commander import Commander
    from sitl.autopilot.events import EventQueue
    from sitl.core.params import ParamRegistry
    from sitl.mavlink.link import Link
    from sitl.runtime.ports import LaunchPort, MissionPort, VehiclePorts, VehicleView

#: ``Out.to`` values: every link and peer, or only the peer that sent the request.
ALL = "all"
REPLY = "reply"

STATUSTEXT_CHUNK = 50


@dataclass(frozen=True, slots=True)
class Inbound:
    """A received message and where it came from."""

    msg: Any
    link: "Link"
    addr: Any
    src_system: int
    src_component: int


@dataclass(frozen=True, slots=True)
class Out:
    """A message to send, and to whom.

    ``to`` is :data:`ALL` (every link and peer), :data:`REPLY` (the peer whose
    message is being handled) or a ``(link, address)`` pair (a queued reply).
    ``sysid`` None: from the vehicle; otherwise e.g. the rocket's id.
    """

    msg: Any
    to: Any = ALL
    sysid: int | None = None


@dataclass(slots=True)
class Context:
    """What a handler may use: the vehicle's ports, our identity, the clocks and the links."""

    ports: "VehiclePorts"
    sysid: int
    sim_us: int
    link_us: int
    unix_us: int
    links: "list[Link]"

    @property
    def vehicle(self) -> "VehicleView":
        return self.ports.vehicle

    @property
    def commands(self) -> "Commander":
        return self.ports.commands

    @property
    def missions(self) -> "MissionPort":
        return self.ports.missions

    @property
    def params(self) -> "ParamRegistry":
        return self.ports.params

    @property
    def launcher(self) -> "LaunchPort":
        return self.ports.launcher

    @property
    def events(self) -> "EventQueue":
        return self.ports.events

    @property
    def time_boot_ms(self) -> int:
        return (self.sim_us // 1000) & 0xFFFFFFFF


class Service:
    """A protocol's state machine: ``on_<MESSAGE>`` handlers and a periodic ``tick``."""

    def tick(self, ctx: Context) -> list["Out"]:
        """Periodic work (retries, timeouts, streams); the default has none."""
        return []


def say(severity: int, text: str, to: Any = None) -> "list[Out]":
    """A STATUSTEXT for people, as :class:`Out` records (``to`` default: the requesting peer)."""
    return [Out(m, REPLY if to is None else to) for m in statustext(severity, text)]


def statustext(severity: int, text: str, chunk_id: int = 0) -> list[Any]:
    """STATUSTEXT message(s) for ``text``: 50-byte chunks with an id when longer (MAVLink 2)."""
    data = text.encode("utf-8", "replace")
    if len(data) <= STATUSTEXT_CHUNK:
        return [MAV.MAVLink_statustext_message(severity, data.ljust(STATUSTEXT_CHUNK, b"\0"))]
    out = []
    chunks = [data[i:i + STATUSTEXT_CHUNK] for i in range(0, len(data), STATUSTEXT_CHUNK)]
    if len(chunks[-1]) == STATUSTEXT_CHUNK:
        chunks.append(b"")  # a full last chunk needs an empty terminator
    for seq, chunk in enumerate(chunks):
        out.append(MAV.MAVLink_statustext_message(severity, chunk.ljust(STATUSTEXT_CHUNK, b"\0"),
                                                  chunk_id, seq))
    return out


def targets_us(msg: Any, sysid: int, component_field: bool = True) -> bool:
    """Whether a message addressed with target_system/target_component is for us.

    target_system 0 (broadcast) or ours; target_component 0 (broadcast) or 1 (the autopilot),
    as ArduPilot accepts them.
    """
    ts = getattr(msg, "target_system", 0)
    if ts not in (0, sysid):
        return False
    if component_field:
        tc = getattr(msg, "target_component", 0)
        if tc not in (0, MAV.MAV_COMP_ID_AUTOPILOT1):
            return False
    return True


def param_name(raw: Any) -> str:
    """A param_id field (str or bytes, NUL padded or not) → the name."""
    if isinstance(raw, bytes):
        raw = raw.decode("ascii", "replace")
    return str(raw).split("\0", 1)[0]
