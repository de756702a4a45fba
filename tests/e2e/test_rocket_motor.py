"""A real motor's launch through the link: MAV_CMD_USER_1 with param1 = 0 fires the vehicle's motor."""

from __future__ import annotations

import pytest

from sitl.mavlink.dialect import MAV, MAV_TYPE_ROCKET

pytestmark = pytest.mark.e2e


def test_the_configured_motor_fires_from_hover50_and_the_report_says_what_happened(simulator):
    c = simulator("--vehicle", "j360", "--scenario", "hover50")
    rocket_heartbeats, rocket_speeds = [], []

    def watch(m):
        if m.get_srcSystem() == 101 and m.get_type() == "HEARTBEAT" and m.type == MAV_TYPE_ROCKET:
            rocket_heartbeats.append(m)
        elif m.get_srcSystem() == 101 and m.get_type() == "VFR_HUD":
            rocket_speeds.append(m.airspeed)
    c.on_message = watch
    assert c.launch(0.0) == MAV.MAV_RESULT_ACCEPTED
    assert c.recv("STATUSTEXT", 10.0, lambda m: "out of the tube" in m.text) is not None
    report = {}
    while not (report.get("LR_DONE") == 1.0):
        m = c.recv("NAMED_VALUE_FLOAT", 60.0, lambda m: m.name.startswith("LR_"))
        assert m is not None, report
        report[m.name] = m.value
    assert 15.0 < report["LR_VR"] < 25.0          # the tube's exit speed, not an input
    assert 0.05 < report["LR_TUBE_T"] < 0.15 and report["LR_PEAKF"] == pytest.approx(560.653, rel=0.01)
    assert 0.5 < report["LR_JVEH"] < 5.0            # what the vehicle felt (N·s)
    assert report["LR_RECOV"] >= 0.0 and report["LR_CRASH"] == 0.0
    assert report["LR_APO"] > 60 and report["LR_VMAX"] > 200 and report["LR_IMPN"] > 1000
    assert report["LR_PITCH"] > 5.0      # the rocket's weight sliding forward in the tube
    # The rocket spoke as its own system while it flew, its speed in VFR_HUD.
    assert rocket_heartbeats and max(rocket_speeds) == pytest.approx(report["LR_VMAX"], rel=0.1)


def test_without_a_motor_param1_zero_is_refused(simulator):
    c = simulator("--scenario", "hover50")
    assert c.launch(0.0) == MAV.MAV_RESULT_DENIED
    m = c.recv("STATUSTEXT", 5.0, lambda m: "Launch refused" in m.text)
    assert m is not None and "positive" in m.text
