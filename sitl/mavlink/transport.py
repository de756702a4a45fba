"""Datagram transports: UDP sockets for real links, an in-memory pair for tests.

A :class:`UdpTransport` sends from its own local socket to a configured remote
(e.g. 127.0.0.1:14550, where a ground station listens), and also answers
whoever writes to it: any address a datagram came from becomes a peer for a
while.  Sockets open in :meth:`open`, never in a constructor.  Only specific
errno-level errors are handled (a closed port on loopback answers with ICMP,
which Linux reports on a later call as ConnectionRefusedError).
"""

from __future__ import annotations

import ipaddress
import socket
from dataclasses import dataclass, field

Address = tuple  # (host, port) or (host, port, flowinfo, scope)

#: A learned peer is dropped after this long without a datagram (link µs).
PEER_TIMEOUT_US = 10_000_000
#: At most this many datagrams are read per poll (a flood cannot starve the loop).
MAX_DATAGRAMS_PER_POLL = 256
MAX_DATAGRAM = 65535


def parse_endpoint(text: str) -> tuple[str, int]:
    """``udp:HOST:PORT`` (or ``HOST:PORT``) → (host, port); ValueError if malformed."""
    s = text[4:] if text.startswith("udp:") else text
    if s.startswith("["):  # [::1]:14550
        host, _, port = s[1:].partition("]:")
    else:
        host, _, port = s.rpartition(":")
    if not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ValueError(f"expected udp:HOST:PORT, got {text!r}")
    ipaddress.ip_address(host if host != "localhost" else "127.0.0.1")  # ValueError if not an IP
    return host, int(port)


@dataclass
class UdpTransport:
    """One UDP output: a local socket, a default remote, and learned peers."""

    remote: tuple[str, int]
    bind_host: str | None = None
    name: str = ""
    peers: dict = field(default_factory=dict)
    sock: socket.socket | None = None
    send_errors: int = 0

    def open(self) -> None:
        host = self.remote[0]
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        bind = self.bind_host or ("::1" if family == socket.AF_INET6 else "127.0.0.1")
        self.sock = socket.socket(family, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sock.bind((bind, 0))

    @property
    def local_address(self) -> Address:
        assert self.sock is not None
        return self.sock.getsockname()

    def close(self) -> None:
        if self.sock is not None:
            self.sock.close()
            self.sock = None

    def fileno(self) -> int:
        assert self.sock is not None
        return self.sock.fileno()

    def receive(self, link_us: int) -> list[tuple[bytes, Address]]:
        """Every datagram waiting (bounded), each with its sender."""
        out = []
        assert self.sock is not None
        for _ in range(MAX_DATAGRAMS_PER_POLL):
            try:
                data, addr = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionRefusedError:
                continue  # an earlier send hit a closed port
            self.peers[addr] = link_us
            out.append((data, addr))
        return out

    def destinations(self, link_us: int) -> list[Address]:
        """The default remote plus peers heard from recently."""
        for addr, seen in list(self.peers.items()):
            if link_us - seen > PEER_TIMEOUT_US:
                del self.peers[addr]
        dests = [self.remote]
        dests += [a for a in self.peers if (a[0], a[1]) != self.remote]
        return dests

    def send(self, data: bytes, addr: Address) -> None:
        assert self.sock is not None
        try:
            self.sock.sendto(data, addr)
        except (ConnectionRefusedError, BlockingIOError, InterruptedError):
            self.send_errors += 1
        except OSError as exc:  # e.g. a peer address of the wrong family
            if exc.errno is None:
                raise
            self.send_errors += 1


@dataclass
class MemoryTransport:
    """An in-memory stand-in for tests: ``inbox`` is read, ``sent`` collects output."""

    name: str = "memory"
    remote: tuple[str, int] = ("memory", 0)
    inbox: list = field(default_factory=list)
    sent: list = field(default_factory=list)

    def open(self) -> None:
        pass

    def close(self) -> None:
        pass

    def receive(self, link_us: int) -> list[tuple[bytes, Address]]:
        out, self.inbox = self.inbox, []
        return out

    def destinations(self, link_us: int) -> list[Address]:
        return [self.remote]

    def send(self, data: bytes, addr: Address) -> None:
        self.sent.append((bytes(data), addr))
