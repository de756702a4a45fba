"""Junk on the wire: random bytes, truncated, oversized and bad-CRC frames."""

from __future__ import annotations

import random

import pytest

from sitl.mavlink.dialect import MAV, new_codec

pytestmark = pytest.mark.e2e

N_RANDOM = 1500
N_TRUNCATED = 400
N_OVERSIZED = 60
N_BAD_CRC = 400


def _valid_frames(codec) -> list[bytes]:
    """A few real packets to cut up (a force disarm among them: it must never act)."""
    return [MAV.MAVLink_command_long_message(1, 1, MAV.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 21196, 0, 0, 0, 0, 0)
            .pack(codec),
            MAV.MAVLink_param_set_message(1, 1, b"ANGLE_MAX", 8000, 9).pack(codec),
            MAV.MAVLink_mission_count_message(1, 1, 3, 0).pack(codec),
            MAV.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3).pack(codec)]


def test_random_bytes(target):
    rng = random.Random(1)
    for _ in range(N_RANDOM):
        target.raw(bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300))))
    target.check_healthy()


def test_truncated_frames(target):
    rng = random.Random(2)
    frames = _valid_frames(new_codec(240, 1))
    for _ in range(N_TRUNCATED):
        f = rng.choice(frames)
        target.raw(f[:rng.randint(1, len(f) - 1)])
    target.check_healthy()


def test_oversized_datagrams(target):
    rng = random.Random(3)
    for i in range(N_OVERSIZED):
        # A header that claims 255 bytes of payload, then far more than that (up to 60 KB).
        body = bytes([0xFD, 255, 0, 0, 0, 240, 1, 76, 0, 0]) + bytes(rng.getrandbits(8) for _ in range(400))
        target.raw((body * (1 + i * 3))[:60000])
    target.check_healthy()  # and the next clean datagram is understood


def test_bad_crc_frames(target):
    rng = random.Random(4)
    frames = _valid_frames(new_codec(240, 1))
    for _ in range(N_BAD_CRC):
        f = bytearray(rng.choice(frames))
        f[-1] ^= 1 + rng.randint(0, 254)  # break the checksum
        target.raw(bytes(f))
    # The force disarm and the PARAM_SET in those frames must not have acted.
    target.check_healthy()
