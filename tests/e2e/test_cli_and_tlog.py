"""The sitl command: its one-line greeting, bad arguments, and the .tlog it writes."""

from __future__ import annotations

import subprocess
import sys

import pytest

from sitl.mavlink.client import VehicleClient, free_udp_port, spawn_simulator
from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e


def _run(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sitl", *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("args,needle", [
    (["--scenario", "moon"], "invalid choice"),
    (["--speedup", "fast"], "expected a positive number or 'max'"),
    (["--out", "udp:nowhere"], "expected udp:HOST:PORT"),
    (["--home", "91,0,0"], "home out of range"),
    (["--duration", "-1"], "--duration must be a positive"),
])
def test_bad_arguments_exit_2_with_a_message(args, needle):
    r = _run(*args)
    assert r.returncode == 2 and needle in r.stderr and "Traceback" not in r.stderr


def test_bad_vehicle_file_exits_2_naming_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: default\nname: bad\nrotor: {max_speed_radps: -5}\n")
    r = _run("--vehicle", str(bad))
    assert r.returncode == 2 and "rotor.max_speed_radps: must be > 0" in r.stderr and str(bad) in r.stderr
    assert "Traceback" not in r.stderr


def test_greeting_and_duration(tmp_path):
    port = free_udp_port()
    r = _run("--out", f"udp:127.0.0.1:{port}", "--speedup", "max", "--duration", "2")
    assert r.returncode == 0
    first = r.stdout.splitlines()[0]
    assert f"udp:127.0.0.1:{port}" in first and "mavproxy.py --master udpin:127.0.0.1" in first
    assert "stopped after 2.0 s simulated" in r.stdout


def test_tlog_records_both_directions_and_parses_back(tmp_path):
    tlog = tmp_path / "flight.tlog"
    sp = spawn_simulator(["--tlog", str(tlog), "--scenario", "hover50"])
    c = VehicleClient(sp.url)
    try:
        c.wait_heartbeat(20.0)
        assert c.launch(60.0) == MAV.MAV_RESULT_ACCEPTED
        c.recv("NAMED_VALUE_FLOAT", 5.0, lambda m: m.name == "LR_DONE" and m.value == 1.0)
    finally:
        c.close()
        sp.stop()
        sp.assert_clean()
        sp.discard_log()
    from pymavlink import mavutil
    log = mavutil.mavlink_connection(str(tlog))
    counts: dict[str, int] = {}
    last_t = 0.0
    while True:
        m = log.recv_match()
        if m is None:
            break
        counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
        assert m._timestamp >= last_t - 1e-6  # monotonic time stamps
        last_t = m._timestamp
    assert counts.get("HEARTBEAT", 0) >= 2 and counts.get("ATTITUDE", 0) >= 10
    assert counts.get("COMMAND_LONG", 0) >= 1 and counts.get("COMMAND_ACK", 0) >= 1  # received and sent
    assert counts.get("NAMED_VALUE_FLOAT", 0) >= 5
    # pymavlink's own log dumper reads it too.
    dump = subprocess.run([sys.executable, "-m", "pymavlink.tools.mavlogdump", "--types", "COMMAND_ACK",
                           str(tlog)], capture_output=True, text=True, timeout=60)
    if dump.returncode != 0:  # older pymavlink: the tool is a script, not a module
        dump = subprocess.run(["mavlogdump.py", "--types", "COMMAND_ACK", str(tlog)], capture_output=True,
                              text=True, timeout=60)
    assert "COMMAND_ACK" in dump.stdout and "31010" in dump.stdout


def test_instance_offsets_ports_and_system_id():
    # --instance 2: default outputs 14570 (ground stations, +10·N) and 14542 (API, +N), system id 3.
    from sitl.mavlink.client import VehicleClient
    client = VehicleClient("udpin:127.0.0.1:14570", target_system=3)
    proc = subprocess.Popen([sys.executable, "-m", "sitl", "--instance", "2", "--speedup", "max",
                             "--duration", "30"], stdout=subprocess.PIPE, text=True)
    try:
        hb = client.wait_heartbeat(20.0)
        assert hb.get_srcSystem() == 3
        assert client.command(MAV.MAV_CMD_GET_MESSAGE_INTERVAL, 30) == MAV.MAV_RESULT_ACCEPTED
    finally:
        client.close()
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert "udp:127.0.0.1:14570 and udp:127.0.0.1:14542" in out and "system 3" in out
