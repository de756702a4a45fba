"""A pymavlink client flies a launch mission from mission_files/ over real UDP."""

from __future__ import annotations

import math
import time

import pytest
from helpers.paths import MISSIONS

from sitl.autopilot.mission.files import load_mission_file
from sitl.mavlink.client import mission_items_to_messages
from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e


def test_arm_takeoff_mission_launch_energy_rocket_land(simulator):
    c = simulator()
    items = load_mission_file(MISSIONS / "launch_60mps.waypoints")
    assert c.upload_mission(mission_items_to_messages(items)) == MAV.MAV_MISSION_ACCEPTED
    assert len(c.download_mission()) == len(items)
    assert c.set_mode("GUIDED") == MAV.MAV_RESULT_ACCEPTED
    assert c.arm() == MAV.MAV_RESULT_ACCEPTED
    assert c.command(MAV.MAV_CMD_MISSION_START) == MAV.MAV_RESULT_ACCEPTED

    seen = {"reached": set(), "rocket_hb": None, "rocket_pos": 0, "energy": {}, "report": {}, "texts": []}
    max_alt = 0.0
    disarmed_at = None
    end = time.monotonic() + 60.0
    while time.monotonic() < end:
        m = c.recv(None, 1.0, sysid=0)
        if m is None:
            continue
        t = m.get_type()
        src = m.get_srcSystem()
        if src == 101:  # the rocket's own system
            if t == "HEARTBEAT":
                seen["rocket_hb"] = m
            elif t == "GLOBAL_POSITION_INT":
                seen["rocket_pos"] += 1
            continue
        if t == "MISSION_ITEM_REACHED":
            seen["reached"].add(m.seq)
        elif t == "NAMED_VALUE_FLOAT":
            if m.name.startswith(("LR_", "E_")):   # (IMP_*: the predicted impact, docs/launch-safety.md)
                (seen["report"] if m.name.startswith("LR_") else seen["energy"])[m.name] = m.value
        elif t == "STATUSTEXT":
            seen["texts"].append(m.text)
        elif t == "GLOBAL_POSITION_INT":
            max_alt = max(max_alt, m.relative_alt / 1000.0)
            last_pos = m
        elif t == "HEARTBEAT" and src == 1 and not m.base_mode & MAV.MAV_MODE_FLAG_SAFETY_ARMED \
                and seen["reached"]:
            disarmed_at = time.monotonic()
            break
    assert disarmed_at is not None, f"never landed and disarmed; texts: {seen['texts'][-5:]}"
    assert seen["reached"] >= {1, 2, 3, 4, 5}
    assert 49.0 < max_alt < 52.0
    # The launch: 60 m/s, the default momentum model's 0.74 m/s recoil.
    assert seen["report"]["LR_VR"] == pytest.approx(60.0)
    assert seen["report"]["LR_QSPEED"] == pytest.approx(60 * 0.05 * 4 / 4.05 / 4, rel=1e-3)
    assert seen["report"]["LR_RECOV"] > 0
    assert any("Launch: rocket away" in s for s in seen["texts"])
    # The rocket appeared as its own vehicle and flew.
    assert seen["rocket_hb"] is not None and seen["rocket_hb"].type == MAV.MAV_TYPE_ROCKET
    assert seen["rocket_pos"] >= 10
    # Energy: after landing, E_POT ≈ 0; E_TOT = sum of parts.
    e = seen["energy"]
    assert set(e) == {"E_KIN", "E_POT", "E_ROT", "E_TOT", "E_SPEC"}
    assert e["E_TOT"] == pytest.approx(e["E_KIN"] + e["E_POT"] + e["E_ROT"], abs=1e-3)
    assert math.hypot(last_pos.lat / 1e7 - 54.648056, last_pos.lon / 1e7 - 24.061944) < 2e-5


def test_energy_matches_the_hover_state(simulator):
    c = simulator("--scenario", "hover50")
    m = c.recv("NAMED_VALUE_FLOAT", 5.0, lambda m: m.name == "E_POT")
    # 5 kg at 50 m: m g h = 2452.5 J; specific energy g h = 490.5 J/kg (Table 7's t = 0 row).
    assert m.value == pytest.approx(5 * 9.81 * 50, rel=1e-4)
    spec = c.recv("NAMED_VALUE_FLOAT", 5.0, lambda m: m.name == "E_SPEC")
    assert spec.value == pytest.approx(490.5, rel=1e-4)
