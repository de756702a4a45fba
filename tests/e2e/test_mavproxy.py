"""Interoperability with MAVProxy, a real ground station, run headless over UDP."""

from __future__ import annotations

import re
import time

import pytest
from helpers.paths import MISSIONS
from helpers.mavproxy import MavProxy

from sitl.config import load_vehicle
from sitl.mavlink.client import free_udp_port, spawn_simulator
from sitl.runtime.simulation import Simulation

pytestmark = pytest.mark.e2e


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
    line = mp.expect(" parameters")
    got = re.search(r"Received (\d+) parameters", line)
    # Every parameter the vehicle serves (all owners), as the vehicle itself counts them.
    assert got and int(got.group(1)) == len(Simulation(load_vehicle("default").vehicle).params), line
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
