"""A socket-free MAVLink harness: a Simulation, in-memory links, a manual clock, a peer codec."""

from __future__ import annotations

from typing import Any

from sitl.config import load_vehicle
from sitl.mavlink.dialect import MAV, new_codec
from sitl.mavlink.link import Link
from sitl.mavlink.transport import MemoryTransport
from sitl.mavlink.vehicle import MavlinkVehicle
from sitl.runtime.clock import ManualClock
from sitl.runtime.simulation import Simulation

PEER = ("127.0.0.1", 40000)


class Harness:
    """One vehicle, ``n_links`` memory links; ``send`` injects, ``take`` collects what went out."""

    def __init__(self, scenario: str = "ground", n_links: int = 1, trusted: tuple[int, ...] = ()) -> None:
        cfg = load_vehicle("default")
        self.sim = Simulation(cfg.vehicle, scenario=scenario, param_overrides=cfg.param_overrides)
        self.clock = ManualClock()
        self.transports = [MemoryTransport(name=f"mem{i}", remote=("127.0.0.1", 50000 + i)) for i in range(n_links)]
        self.links = [Link(t, 1, index=i, trusted=i in trusted) for i, t in enumerate(self.transports)]
        self.vehicle = MavlinkVehicle(self.sim, self.links, 1, lambda _t: self.clock.now_us, lambda: 1.8e9)
        self.peer = new_codec(255, 190)
        self.decoder = new_codec(254, 0)

    def send(self, msg: Any, link: int = 0, codec: Any = None, raw: bytes | None = None) -> None:
        data = raw if raw is not None else msg.pack(codec or self.peer)
        self.transports[link].inbox.append((data, PEER))
        self.vehicle.poll()

    def take(self, link: int = 0) -> list[Any]:
        """Messages sent on ``link`` since the last call (decoded)."""
        out = []
        for data, _addr in self.transports[link].sent:
            self.decoder.buf = bytearray()
            self.decoder.buf_index = 0
            for m in self.decoder.parse_buffer(data) or []:
                out.append(m)
        self.transports[link].sent.clear()
        return out

    def of(self, msgs: list[Any], mtype: str) -> list[Any]:
        return [m for m in msgs if m.get_type() == mtype]

    def advance(self, seconds: float, flush_every_s: float = 0.01) -> None:
        """Advance the link clock (and the simulation) with the vehicle's periodic work."""
        steps = int(round(seconds / flush_every_s))
        for _ in range(steps):
            self.clock.advance(int(flush_every_s * 1e6))
            self.sim.run_for(flush_every_s)
            self.vehicle.poll()
            self.vehicle.flush()

    def command(self, cmd: int, *p: float, target: tuple[int, int] = (1, 1)) -> Any:
        p = list(p) + [0.0] * (7 - len(p))
        return MAV.MAVLink_command_long_message(target[0], target[1], cmd, 0, *p)


def mission_item(seq: int, cmd: int = 16, frame: int = 3, lat: float = 54.6481, lon: float = 24.0620,
                 alt: float = 20.0, p: tuple = (0, 0, 0, 0), current: int = 0) -> Any:
    """A MISSION_ITEM_INT for system 1 (a waypoint 20 m above home near the default home)."""
    return MAV.MAVLink_mission_item_int_message(1, 1, seq, frame, cmd, current, 1, *p,
                                                int(lat * 1e7), int(lon * 1e7), alt, 0)


def upload(h: Harness, items: list[Any], link: int = 0) -> list[Any]:
    """Upload ``items`` through the harness, checking each request; returns the MISSION_ACKs."""
    h.send(MAV.MAVLink_mission_count_message(1, 1, len(items), 0), link)
    for it in items:
        reqs = h.of(h.take(link), "MISSION_REQUEST")
        assert reqs and reqs[-1].seq == it.seq
        h.send(it, link)
    return h.of(h.take(link), "MISSION_ACK")
