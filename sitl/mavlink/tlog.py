"""Telemetry logs: the standard .tlog format.

A flat sequence of records, each an 8-byte big-endian count of microseconds
since the Unix epoch followed by one raw MAVLink packet (pymavlink's
``mavlogfile``, MAVProxy's logger).  Every message the vehicle sends or
receives is written; SETUP_SIGNING never is (it carries the key).  Time stamps
follow *simulated* time from the moment the simulator started, so a run at
100x still plots on its own time axis.  The low two bits are cleared (readers
take them as a link number).
"""

from __future__ import annotations

import struct
from typing import BinaryIO, Callable

SETUP_SIGNING_ID = 256


class TlogWriter:
    """Appends packets to an open binary file."""

    def __init__(self, stream: BinaryIO, stamp_us: Callable[[], int]) -> None:
        self._f = stream
        self._stamp_us = stamp_us
        self.records = 0

    def write(self, packet: bytes, msg_id: int) -> None:
        """Log one raw packet (skipped for SETUP_SIGNING)."""
        if msg_id == SETUP_SIGNING_ID:
            return
        self._f.write(struct.pack(">Q", self._stamp_us() & ~3) + packet)
        self.records += 1

    def close(self) -> None:
        self._f.flush()
        self._f.close()
