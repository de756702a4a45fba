"""MAVLink 2 signing over real UDP: unsigned, wrong keys and replays rejected; MAVProxy signs."""

from __future__ import annotations

import hashlib
import time

import pytest
from helpers.mavproxy import MavProxy

from sitl.mavlink.client import VehicleClient, free_udp_port, spawn_simulator
from sitl.mavlink.dialect import MAV, new_codec

pytestmark = pytest.mark.e2e

PASS = "rocketquad"  # MAVProxy splits its command line on spaces: one word
KEY = hashlib.sha256(PASS.encode()).digest()


def _ack(c, cmd, timeout=1.5):
    return c.recv("COMMAND_ACK", timeout, lambda m: m.command == cmd)


def test_signing_end_to_end():
    signed_port, trusted_port = free_udp_port(), free_udp_port()
    sp = spawn_simulator(["--scenario", "hover50", "--signing-passphrase", PASS,
                          "--unsigned-out", f"udp:127.0.0.1:{trusted_port}"], port=signed_port, speedup="1",
                         capture=True)
    good = VehicleClient(f"udpin:127.0.0.1:{signed_port}")
    trusted = VehicleClient(f"udpin:127.0.0.1:{trusted_port}", source_system=251)
    try:
        good.conn.setup_signing(KEY, sign_outgoing=False)  # listen first: everything it sends is signed
        hb = good.wait_heartbeat(20.0)
        assert hb.get_signed()
        vehicle = next(iter(good.conn.clients))
        cmd = MAV.MAV_CMD_GET_MESSAGE_INTERVAL
        # Unsigned: rejected.
        unsigned = new_codec(240, 190)
        good.conn.port.sendto(MAV.MAVLink_command_long_message(1, 1, cmd, 0, 30, 0, 0, 0, 0, 0, 0)
                              .pack(unsigned), vehicle)
        # Wrongly signed: rejected.
        wrong = new_codec(241, 190)
        wrong.signing.secret_key, wrong.signing.sign_outgoing = hashlib.sha256(b"nope").digest(), True
        wrong.signing.timestamp = int((time.time() - 1420070400) * 1e5)
        good.conn.port.sendto(MAV.MAVLink_command_long_message(1, 1, cmd, 0, 30, 0, 0, 0, 0, 0, 0)
                              .pack(wrong), vehicle)
        assert _ack(good, cmd) is None
        # Correctly signed: answered.
        right = new_codec(242, 190)
        right.signing.secret_key, right.signing.sign_outgoing = KEY, True
        right.signing.timestamp = int((time.time() - 1420070400) * 1e5)
        packet = MAV.MAVLink_command_long_message(1, 1, cmd, 0, 31, 0, 0, 0, 0, 0, 0).pack(right)
        good.conn.port.sendto(packet, vehicle)
        assert _ack(good, cmd).result == MAV.MAV_RESULT_ACCEPTED
        # The same signed packet again: a replay (old time stamp), rejected.
        time.sleep(1.2)  # past the duplicate-command window: only the signature check can refuse it
        good.conn.port.sendto(packet, vehicle)
        assert _ack(good, cmd) is None
        # The trusted output takes unsigned commands (for MAVSDK, which cannot sign)...
        trusted.wait_heartbeat(10.0)
        assert trusted.command(cmd, 30) == MAV.MAV_RESULT_ACCEPTED
        # ... and MAVProxy with the same passphrase signs and is obeyed.
        mp = MavProxy(signed_port, extra=["--mav20", f"--cmd=signing key {PASS}"])
        try:
            good.close()  # free the port: MAVProxy listens on it now
            mp.expect("Detected vehicle 1:1")
            mp.send("mode LOITER")
            mp.expect("DO_SET_MODE: ACCEPTED")
        finally:
            mp.close()
    finally:
        trusted.close()
        sp.stop()
        sp.assert_clean()
        sp.discard_log()
    out = sp.process.stdout.read()
    signed_line = next(line for line in out.splitlines() if f"udp:127.0.0.1:{signed_port}:" in line)
    assert "rejected" in signed_line
    rejected = int(signed_line.split("signing:")[1].split("rejected")[0].split(",")[1].strip())
    assert rejected >= 3  # unsigned, wrong key, replay
