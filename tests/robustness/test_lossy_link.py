"""A lossy link: a UDP proxy drops, duplicates and reorders datagrams in both directions."""

from __future__ import annotations

import random
import select
import socket
import threading
import time

import pytest

from sitl.mavlink.client import (
    ClientError,
    VehicleClient,
    free_udp_port,
    mission_item,
    spawn_simulator,
)
from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e

LOSS, DUPLICATE, REORDER = 0.20, 0.10, 0.10


class LossyProxy:
    """Simulator → proxy port → client port, and back, with faults.

    The simulator sends to ``listen_port``; the proxy forwards to the client's
    ``client_port`` from a second socket, which the client answers.
    """

    def __init__(self, client_port: int, loss: float, dup: float, reorder: float, seed: int = 7) -> None:
        self.rng = random.Random(seed)
        self.loss, self.dup, self.reorder = loss, dup, reorder
        self.vehicle_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.vehicle_side.bind(("127.0.0.1", 0))
        self.client_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.client_side.bind(("127.0.0.1", 0))
        self.listen_port = self.vehicle_side.getsockname()[1]
        self.client_addr = ("127.0.0.1", client_port)
        self.vehicle_addr = None
        self.stats = {"forwarded": 0, "dropped": 0, "duplicated": 0, "reordered": 0}
        self._held: dict[str, bytes | None] = {"up": None, "down": None}
        self._stop = False
        for s in (self.vehicle_side, self.client_side):
            s.setblocking(False)
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _forward(self, direction: str, sock: socket.socket, data: bytes, addr) -> None:
        r = self.rng.random()
        if r < self.loss:
            self.stats["dropped"] += 1
            return
        copies = 2 if self.rng.random() < self.dup else 1
        self.stats["duplicated"] += copies - 1
        if self._held[direction] is None and self.rng.random() < self.reorder:
            self._held[direction] = data  # send it after the next one
            self.stats["reordered"] += 1
            return
        for _ in range(copies):
            sock.sendto(data, addr)
            self.stats["forwarded"] += 1
        held, self._held[direction] = self._held[direction], None
        if held is not None:
            sock.sendto(held, addr)

    def _run(self) -> None:
        direction_of = {self.vehicle_side: "down", self.client_side: "up"}
        while not self._stop:
            try:
                ready, _, _ = select.select(list(direction_of), [], [], 0.05)
            except OSError:
                return
            for sock in ready:
                try:
                    data, addr = sock.recvfrom(65535)
                except (socket.timeout, BlockingIOError):
                    continue
                except OSError:
                    return
                direction = direction_of[sock]
                if direction == "down":
                    self.vehicle_addr = addr
                    self._forward("down", self.client_side, data, self.client_addr)
                elif self.vehicle_addr is not None:
                    self._forward("up", self.vehicle_side, data, self.vehicle_addr)

    def close(self) -> None:
        self._stop = True
        self.thread.join(2.0)
        self.vehicle_side.close()
        self.client_side.close()


@pytest.fixture
def lossy():
    def start(loss=LOSS, dup=DUPLICATE, reorder=REORDER):
        client_port = free_udp_port()
        proxy = LossyProxy(client_port, loss, dup, reorder)
        sp = spawn_simulator(["--scenario", "hover50"], port=proxy.listen_port, speedup="1")
        client = VehicleClient(f"udpin:127.0.0.1:{client_port}")
        client.wait_heartbeat(20.0)
        started.append((proxy, sp, client))
        return proxy, client
    started = []
    yield start
    for proxy, sp, client in started:
        client.close()
        sp.stop()
        sp.assert_clean()
        sp.discard_log()
        proxy.close()


def test_mission_upload_and_download_complete_by_retries(lossy):
    proxy, c = lossy()
    items = [mission_item(0, 0, 16, lat_deg=54.648056, lon_deg=24.061944, alt_m=46.0, current=1)]
    items += [mission_item(i, 3, 16, lat_deg=54.6481 + i * 1e-5, lon_deg=24.062, alt_m=50.0) for i in range(1, 12)]
    # Each item is asked for up to 8 times by the vehicle (at 20 % loss each way a round trip fails
    # 36 % of the time: an upload of 12 items runs out about once in 300), so a ground station starts
    # the upload again when the vehicle gives up, as QGroundControl does.  Only that protocol failure
    # (the vehicle's error ack, or no answer: ClientError) is retried; anything else fails the test.
    results: list = []
    for _ in range(3):
        try:
            results.append(c.upload_mission(items, timeout_s=30.0))
        except ClientError as exc:
            results.append(f"no answer: {exc}")
            continue
        if results[-1] == MAV.MAV_MISSION_ACCEPTED:
            break
    assert results[-1] == MAV.MAV_MISSION_ACCEPTED, results
    # A round trip fails 36 % of the time at 20 % loss each way: 12 requests an item leave it a
    # 5e-6 chance of never arriving (the client's default 8 left 3e-4 an item, which a CI run met).
    got = c.download_mission(timeout_s=30.0, retries=12)
    assert [(m.seq, m.x, m.y) for m in got] == [(i.seq, i.x, i.y) for i in items]
    assert proxy.stats["dropped"] > 5 and proxy.stats["duplicated"] > 0 and proxy.stats["reordered"] > 0
    print(f"lossy link: {proxy.stats}")  # docs/reliability.md's figures (pytest -s)


def test_duplicated_command_executes_once(lossy):
    proxy, c = lossy(loss=0.0, dup=1.0, reorder=0.0)  # every datagram twice, nothing lost
    c.conn.mav.command_long_send(1, 1, MAV.MAV_CMD_USER_1, 0, 60, 0, 0, 0, 0, 0, 0)
    acks, launches = [], 0
    end = time.monotonic() + 3.0
    while time.monotonic() < end:
        m = c.recv(["COMMAND_ACK", "STATUSTEXT"], 0.5)
        if m is None:
            continue
        if m.get_type() == "COMMAND_ACK" and m.command == MAV.MAV_CMD_USER_1:
            acks.append(m.result)
        elif m.get_type() == "STATUSTEXT" and "rocket away" in m.text:
            launches += 1
    # The vehicle answered each copy (and the proxy doubled each answer), all ACCEPTED: had the
    # second copy executed, it would have been DENIED for want of a rocket.  One launch, seen twice.
    assert acks and set(acks) == {MAV.MAV_RESULT_ACCEPTED}
    assert launches == 2
