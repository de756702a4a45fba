"""The side link under the JSON backend: the rocket's system, on an in-memory link."""

from __future__ import annotations

import json
import struct

import pytest

from sitl.backends.ardupilot_json import JsonBackend
from sitl.mavlink.dialect import MAV, MAV_TYPE_ROCKET, new_codec
from sitl.mavlink.link import Link
from sitl.mavlink.side_link import SideLink
from sitl.mavlink.transport import MemoryTransport
from sitl.runtime.simulation import Simulation

GCS = ("127.0.0.1", 14550)


def side(vehicle):
    sim = Simulation(vehicle, scenario="hover50", autopilot=False, seed=3)
    t = MemoryTransport(GCS)
    t.open()
    texts: list[str] = []
    return sim, t, SideLink(sim, Link(t, 101), 101, on_text=texts.append), texts


def sent(t: MemoryTransport) -> list:
    codec = new_codec(255)
    out = []
    for data, _ in t.sent:
        out += [m for m in codec.parse_buffer(data) or [] if m.get_type() != "BAD_DATA"]
    t.sent.clear()
    return out


def command(t: MemoryTransport, cmd: int, p1: float, target: int = 101) -> None:
    gcs = new_codec(255, 190)
    t.inbox.append((MAV.MAVLink_command_long_message(target, 1, cmd, 0, p1, 0, 0, 0, 0, 0, 0).pack(gcs),
                    ("127.0.0.1", 40000)))


def test_it_speaks_as_the_rocket_at_its_rates_in_simulated_time(default_vehicle):
    sim, t, s, _ = side(default_vehicle)
    counts: dict[str, int] = {}
    for _ in range(2000):              # 2 s, ticking after every step as serve() does after a frame
        sim.step()
        s.tick()
    for m in sent(t):
        assert m.get_srcSystem() == 101
        if m.get_type() == "HEARTBEAT":
            assert (m.type, m.system_status) == (MAV_TYPE_ROCKET, MAV.MAV_STATE_STANDBY)
        counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    assert counts["HEARTBEAT"] == 2 and counts["GLOBAL_POSITION_INT"] == 20
    assert counts["NAMED_VALUE_FLOAT"] == 4 * 5     # five energies at 2 Hz


def test_mav_cmd_user_1_launches_and_is_acknowledged_with_the_report(default_vehicle):
    sim, t, s, texts = side(default_vehicle)
    s.tick()
    sent(t)
    command(t, MAV.MAV_CMD_USER_1, 55.0)
    assert s.poll() == 1
    msgs = sent(t)
    acks = [m for m in msgs if m.get_type() == "COMMAND_ACK"]
    assert [(a.command, a.result, a.target_system, a.target_component) for a in acks] == [
        (MAV.MAV_CMD_USER_1, MAV.MAV_RESULT_ACCEPTED, 255, 190)]
    lr = {m.name: m.value for m in msgs if m.get_type() == "NAMED_VALUE_FLOAT"}
    assert lr["LR_VR"] == pytest.approx(55.0) and lr["LR_DONE"] == 0.0
    assert any("rocket away at 55.00" in x for x in texts)


@pytest.mark.parametrize("cmd, p1, result", [
    (MAV.MAV_CMD_USER_1, -5.0, MAV.MAV_RESULT_DENIED),
    (MAV.MAV_CMD_USER_1, float("inf"), MAV.MAV_RESULT_ACCEPTED),   # not finite: the default velocity
    (MAV.MAV_CMD_COMPONENT_ARM_DISARM, 1.0, MAV.MAV_RESULT_UNSUPPORTED),
])
def test_bad_or_foreign_commands_get_result_codes(default_vehicle, cmd, p1, result):
    sim, t, s, texts = side(default_vehicle)
    command(t, cmd, p1)
    s.poll()
    acks = [m for m in sent(t) if m.get_type() == "COMMAND_ACK"]
    assert [a.result for a in acks] == [result]
    if result == MAV.MAV_RESULT_DENIED:
        assert any("Launch refused" in x for x in texts) and sim.rocket_loaded


def test_commands_for_other_systems_are_not_ours(default_vehicle):
    sim, t, s, _ = side(default_vehicle)
    command(t, MAV.MAV_CMD_USER_1, 55.0, target=1)
    s.poll()
    assert not [m for m in sent(t) if m.get_type() == "COMMAND_ACK"] and sim.rocket_loaded


def test_mav_cmd_user_2_resets_the_scenario_and_arducopter_sees_time_go_back(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50", autopilot=False, seed=3)
    backend = JsonBackend(sim)
    t = MemoryTransport(GCS)
    s = SideLink(sim, Link(t, 101), 101, reset=backend.reset)
    for k in range(1, 301):
        backend.handle(struct.pack("<HHI16H", 18458, 1000, k, *([1000] * 16)))   # motors off: it falls
    assert sim.state.pos_ned_m[2] > -50.0 and backend.t_frame_s == pytest.approx(0.3)
    command(t, MAV.MAV_CMD_USER_2, 7.0)
    s.poll()
    assert [a.result for a in sent(t) if a.get_type() == "COMMAND_ACK"] == [MAV.MAV_RESULT_DENIED]
    command(t, MAV.MAV_CMD_USER_2, 2.0)
    s.poll()
    msgs = sent(t)
    assert [a.result for a in msgs if a.get_type() == "COMMAND_ACK"] == [MAV.MAV_RESULT_ACCEPTED]
    assert any(m.get_type() == "STATUSTEXT" and "Reset to scenario hover50" in m.text for m in msgs)
    doc = json.loads(backend.handle(struct.pack("<HHI16H", 18458, 1000, 301, *([1000] * 16))))
    assert doc["timestamp"] == pytest.approx(0.001) and doc["position"][2] == pytest.approx(-50.0, abs=0.01)


def test_param1_zero_launches_at_lnch_vel_as_the_servo_trigger_does(default_vehicle):
    sim, t, s, texts = side(default_vehicle)
    sim.params.set("LNCH_VEL", 72.0)
    command(t, MAV.MAV_CMD_USER_1, 0.0)
    s.poll()
    assert [a.result for a in sent(t) if a.get_type() == "COMMAND_ACK"] == [MAV.MAV_RESULT_ACCEPTED]
    assert any("rocket away at 72.00" in x for x in texts)
