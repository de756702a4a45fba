"""MAVProxy as a user drives it: link quality, RC overrides, the fence, parameters and files over FTP."""

from __future__ import annotations

import re
import socket
import time

import pytest
from helpers.mavproxy import MavProxy

from sitl.config import load_vehicle
from sitl.mavlink.client import VehicleClient, free_udp_port, spawn_simulator
from sitl.mavlink.dialect import MAV
from sitl.runtime.simulation import Simulation

pytestmark = pytest.mark.e2e

MODULES = "link,mode,cmdlong,arm,wp,param,rc,fence,ftp"


@pytest.fixture
def flying():
    """A simulator at 5x with MAVProxy on one output and a pymavlink observer on another."""
    port, watch = free_udp_port(), free_udp_port()
    sp = spawn_simulator(["--scenario", "ground", "--out", f"udp:127.0.0.1:{watch}"], port=port, speedup="5")
    mp = MavProxy(port, extra=[f"--default-modules={MODULES}"])
    obs = VehicleClient(f"udpin:127.0.0.1:{watch}")
    # The observer reads only when asked (MAVProxy's commands take wall time in between): give its
    # socket room for that much telemetry, or the kernel drops the newest datagrams and _latest()
    # reads an old altitude.
    obs.conn.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 * 1024 * 1024)
    yield mp, obs
    obs.close()
    mp.close()
    sp.stop()
    sp.assert_clean()
    sp.discard_log()


def _latest(obs: VehicleClient, mtype: str):
    """The newest message of ``mtype``: what is queued is read and only the last kept."""
    last = obs.recv(mtype, 3.0)
    assert last is not None, f"no {mtype}"
    while (m := obs.recv(mtype, 0.02)) is not None:
        last = m
    return last


def _altitude(obs: VehicleClient) -> float:
    return _latest(obs, "GLOBAL_POSITION_INT").relative_alt / 1000.0


def _positions_for(obs: VehicleClient, seconds: float):
    """GLOBAL_POSITION_INT, in order, until ``seconds`` of the vehicle's time (its time_boot_ms) have
    passed from the newest one now: waits on simulated time, never on the wall clock's."""
    first = _latest(obs, "GLOBAL_POSITION_INT")
    deadline = time.monotonic() + 60.0 + seconds  # bounds the wait; measures nothing
    while True:
        m = obs.recv("GLOBAL_POSITION_INT", 3.0)
        assert m is not None, "no GLOBAL_POSITION_INT"
        assert time.monotonic() < deadline, "the vehicle's clock stopped"
        yield m
        if m.time_boot_ms - first.time_boot_ms >= seconds * 1000.0:
            return


def _altitude_after(obs: VehicleClient, seconds: float) -> float:
    """The altitude (m) ``seconds`` of simulated time from now."""
    last = None
    for last in _positions_for(obs, seconds):
        pass
    assert last is not None
    return last.relative_alt / 1000.0


def _take_off(mp: MavProxy, alt: int) -> None:
    mp.send("mode GUIDED")
    mp.expect("DO_SET_MODE: ACCEPTED")
    mp.send("arm throttle")
    mp.expect("COMPONENT_ARM_DISARM: ACCEPTED")
    mp.send(f"takeoff {alt}")
    mp.expect("NAV_TAKEOFF: ACCEPTED")


def test_link_shows_no_loss_and_rc_override_climbs_in_alt_hold(flying):
    mp, obs = flying
    mp.expect("Detected vehicle 1:1")
    _take_off(mp, 15)
    obs.wait_heartbeat(10.0)
    # The take-off reaches 14 m within 30 s of the vehicle's time (at 1 m/s or more), or the test fails.
    assert any(m.relative_alt >= 14000 for m in _positions_for(obs, 30.0)), "the take-off did not reach 14 m"
    mp.send("link")
    line = mp.expect("% loss")
    got = re.search(r"\((\d+) packets.* (\d+) lost, ([\d.]+)% loss", line)
    assert got and int(got.group(1)) > 100 and int(got.group(2)) == 0 and float(got.group(3)) == 0.0, line
    mp.send("mode ALT_HOLD")
    mp.expect("DO_SET_MODE: ACCEPTED")
    before = _altitude(obs)
    mp.send("rc 3 1800")  # throttle stick up: climb
    climbed = _altitude_after(obs, 7.5) - before
    # Throttle 80 %: (0.8 - 0.55) / 0.45 of PILOT_SPEED_UP's 2.5 m/s, about 1.4 m/s.
    assert climbed > 5.0, climbed
    rc = _latest(obs, "RC_CHANNELS")
    assert rc.chan3_raw == 1800 and rc.chan1_raw == 1500
    mp.send("rc 3 0")  # released: back to neutral, the height holds
    held = _altitude_after(obs, 2.5)
    assert abs(_altitude_after(obs, 5.0) - held) < 0.5


def test_fence_enable_and_a_breach_triggers_rtl(flying):
    mp, obs = flying
    mp.expect("Detected vehicle 1:1")
    mp.expect("Received")  # MAVProxy's parameter download on connect
    mp.send("param set FENCE_ALT_MAX 25")
    mp.send("fence enable")
    mp.expect("DO_FENCE_ENABLE: ACCEPTED")
    mp.expect("fence enabled")  # MAVProxy reads it from SYS_STATUS's geofence bits
    _take_off(mp, 40)
    mp.expect("Fence breached: alt max, RTL", timeout_s=30)
    mp.expect("Mode RTL")   # MAVProxy's own line when the heartbeat's mode changes
    status = obs.recv("FENCE_STATUS", 3.0, lambda m: m.breach_count > 0)
    assert status is not None and status.breach_type == MAV.FENCE_BREACH_MAXALT


def test_param_ftp_and_ftp_list():
    port = free_udp_port()
    sp = spawn_simulator(["--scenario", "ground"], port=port, speedup="1")
    mp = MavProxy(port, extra=[f"--default-modules={MODULES}"])
    try:
        mp.expect("Detected vehicle 1:1")
        mp.send("param ftp")
        line = mp.expect("parameters (ftp)", timeout_s=20)
        n = int(re.search(r"Received (\d+) parameters", line).group(1))
        assert n == len(Simulation(load_vehicle("default").vehicle).params)  # every one, aliases too
        mp.send("ftp list /")
        mp.expect("params.parm")
        mp.send("ftp list @PARAM")
        mp.expect("param.pck")
    finally:
        mp.close()
        sp.stop()
        sp.assert_clean()
        sp.discard_log()
