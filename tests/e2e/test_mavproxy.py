"""Interoperability with MAVProxy, a real ground station, run headless over UDP."""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import sys
import threading
import time

import pytest

from sitl.mavlink.client import free_udp_port, spawn_simulator

from conftest import MISSIONS

pytestmark = pytest.mark.e2e


class MavProxy:
    """MAVProxy with commands on stdin and its output collected line by line."""

    def __init__(self, port: int, extra: list[str] | None = None) -> None:
        exe = shutil.which("mavproxy.py")
        cmd = [exe] if exe else [sys.executable, "-m", "MAVProxy.mavproxy"]
        cmd += [f"--master=udpin:127.0.0.1:{port}", "--no-state",
                "--default-modules=link,mode,cmdlong,arm,wp,param,signing", *(extra or [])]
        env = dict(os.environ, HOME=os.environ.get("HOME", "/tmp"))
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, bufsize=1, env=env)
        self.lines: queue.Queue[str] = queue.Queue()
        self.log: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def expect(self, text: str, timeout_s: float = 15.0) -> str:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                continue
            self.log.append(line)
            if text in line:
                return line
        raise AssertionError(f"MAVProxy never printed {text!r}; last lines:\n" + "\n".join(self.log[-25:]))

    def close(self) -> None:
        try:
            self.send("exit")
        except (BrokenPipeError, OSError):
            pass
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            self.proc.kill()


@pytest.fixture
def sim_and_mavproxy():
    port = free_udp_port()
    sp = spawn_simulator(["--scenario", "ground"], port=port, speedup="5")
    mp = MavProxy(port)
    yield mp
    mp.close()
    sp.stop()


def test_mavproxy_flies_loads_fetches_and_launches(sim_and_mavproxy):
    mp = sim_and_mavproxy
    mp.expect("Detected vehicle 1:1")
    mp.expect("STABILIZE>")
    mp.send("mode GUIDED")
    mp.expect("DO_SET_MODE: ACCEPTED")
    mp.send("arm throttle")
    mp.expect("COMPONENT_ARM_DISARM: ACCEPTED")
    mp.send("takeoff 20")
    mp.expect("NAV_TAKEOFF: ACCEPTED")
    mp.send(f"wp load {MISSIONS / 'square_40m_survey.waypoints'}")
    mp.expect("MISSION_ACK: TYPE_MISSION: ACCEPTED")
    mp.send("wp list")
    mp.expect("Requesting 8 waypoints")
    mp.send("param fetch")
    mp.expect("Received 52 parameters")
    mp.send("param set WPNAV_SPEED 700")
    for _ in range(10):  # MAVProxy's cache follows the PARAM_VALUE echo
        time.sleep(0.3)
        mp.send("param show WPNAV_SPEED")
        try:
            mp.expect("WPNAV_SPEED      700", timeout_s=1.0)
            break
        except AssertionError:
            continue
    else:
        raise AssertionError("WPNAV_SPEED never became 700 in MAVProxy")
    time.sleep(2.0)  # 10 s simulated at 5x: the vehicle is up at 20 m
    mp.send("long MAV_CMD_USER_1 60")
    mp.expect("USER_1: ACCEPTED")
    mp.expect("Launch: rocket away at 60.00 m/s")
    mp.send("mode RTL")
    mp.expect("RTL>")
