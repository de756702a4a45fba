"""MAVLink heartbeat and command services, with in-memory links and a manual clock: no sockets, no sleeps."""

from __future__ import annotations

import math

import pytest
from mavlink_harness import Harness

from sitl.mavlink.dialect import MAV
from sitl.mavlink.encoders.system import CAPABILITIES


def test_heartbeat_fields_follow_the_vehicle():
    h = Harness()
    h.advance(0.05)
    hb = h.of(h.take(), "HEARTBEAT")[-1]
    assert (hb.type, hb.autopilot, hb.custom_mode) == (MAV.MAV_TYPE_QUADROTOR, MAV.MAV_AUTOPILOT_ARDUPILOTMEGA, 0)
    assert hb.base_mode == 81 and hb.system_status == MAV.MAV_STATE_STANDBY   # ArduCopter's in STABILIZE
    assert hb.get_srcSystem() == 1 and hb.get_srcComponent() == 1
    h2 = Harness("hover50")
    h2.advance(0.05)
    hb = h2.of(h2.take(), "HEARTBEAT")[-1]
    assert hb.base_mode & MAV.MAV_MODE_FLAG_SAFETY_ARMED and hb.custom_mode == 4
    assert hb.system_status == MAV.MAV_STATE_ACTIVE


def test_heartbeat_is_1hz_on_the_link_timeline_on_every_link():
    h = Harness(n_links=2)
    h.advance(3.0)
    for link in (0, 1):
        assert len(h.of(h.take(link), "HEARTBEAT")) in (3, 4)

def test_one_ack_per_command_addressed_to_the_sender():
    h = Harness()
    h.send(h.command(MAV.MAV_CMD_DO_SET_MODE, 1, 4))
    acks = h.of(h.take(), "COMMAND_ACK")
    assert len(acks) == 1 and acks[0].result == MAV.MAV_RESULT_ACCEPTED
    assert (acks[0].target_system, acks[0].target_component) == (255, 190)
    assert h.sim.autopilot.mode_id == 4


def test_unknown_command_is_unsupported_and_foreign_targets_ignored():
    h = Harness()
    h.send(h.command(42424))
    assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_UNSUPPORTED
    h.send(h.command(MAV.MAV_CMD_DO_SET_MODE, 1, 4, target=(7, 1)))  # another system
    h.send(h.command(MAV.MAV_CMD_DO_SET_MODE, 1, 4, target=(1, 50)))  # another component
    assert h.of(h.take(), "COMMAND_ACK") == [] and h.sim.autopilot.mode_id == 0
    h.send(h.command(MAV.MAV_CMD_DO_SET_MODE, 1, 4, target=(0, 0)))  # broadcast: for us
    assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_ACCEPTED


def test_duplicate_command_is_acknowledged_again_but_executed_once():
    h = Harness("hover50")
    launch = h.command(MAV.MAV_CMD_USER_1, 60)
    h.send(launch)
    h.send(launch)  # a retransmission (MAVSDK retries with the same content)
    acks = h.of(h.take(), "COMMAND_ACK")
    assert [a.result for a in acks] == [MAV.MAV_RESULT_ACCEPTED, MAV.MAV_RESULT_ACCEPTED]
    assert h.vehicle.commands.duplicates == 1 and h.vehicle.events.launches == 1
    h.advance(1.5)  # outside the 1 s window it is a new command: refused, no rocket
    h.take()
    h.send(launch)
    msgs = h.take()
    assert h.of(msgs, "COMMAND_ACK")[0].result == MAV.MAV_RESULT_DENIED
    assert any("no rocket" in s.text for s in h.of(msgs, "STATUSTEXT"))


def test_refused_launch_gets_a_result_and_a_reason():
    h = Harness()  # on the ground, disarmed
    h.send(h.command(MAV.MAV_CMD_USER_1, 60))
    msgs = h.take()
    assert h.of(msgs, "COMMAND_ACK")[0].result == MAV.MAV_RESULT_TEMPORARILY_REJECTED
    assert any("disarmed" in s.text for s in h.of(msgs, "STATUSTEXT"))
    for bad in (float("nan"), float("inf"), -3.0):
        h.advance(1.1)
        h.take()
        h.send(h.command(MAV.MAV_CMD_USER_1, bad))
        assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_DENIED
    assert h.sim.rocket_loaded


def test_thesis_model_launch_below_minimum_is_denied_over_the_link():
    h = Harness("hover50")
    h.send(h.command(MAV.MAV_CMD_USER_1, 54.0, 1))  # param2 = 1: the thesis model
    msgs = h.take()
    assert h.of(msgs, "COMMAND_ACK")[0].result == MAV.MAV_RESULT_DENIED
    assert any("54.2494" in s.text for s in h.of(msgs, "STATUSTEXT"))


def test_launch_burst_carries_the_state_just_after_separation():
    h = Harness("hover50")
    h.sim.reset()
    h.send(h.command(MAV.MAV_CMD_USER_1, 57.5, 1))
    msgs = h.take()
    t = h.sim.t_us // 1000
    lpos = [m for m in h.of(msgs, "LOCAL_POSITION_NED") if m.time_boot_ms == t]
    vq = math.sqrt(57.5 ** 2 / 4 - 735.75)
    assert lpos and math.hypot(lpos[0].vx, lpos[0].vy) == pytest.approx(math.cos(math.radians(30)) * vq, rel=1e-6)
    nvf = {m.name: m.value for m in h.of(msgs, "NAMED_VALUE_FLOAT")}
    assert nvf["LR_VR"] == pytest.approx(57.5) and nvf["LR_QSPEED"] == pytest.approx(vq, rel=1e-6)


def test_reset_command_restores_the_scenario():
    h = Harness("hover50")
    h.send(h.command(MAV.MAV_CMD_USER_1, 60))
    h.advance(0.5)
    h.send(h.command(MAV.MAV_CMD_USER_2, 0))
    assert h.of(h.take(), "COMMAND_ACK")[-1].result == MAV.MAV_RESULT_ACCEPTED
    assert h.sim.rocket_loaded and h.sim.state.pos_ned_m == (0.0, 0.0, -50.0)
    h.send(h.command(MAV.MAV_CMD_USER_2, 7))
    assert h.of(h.take(), "COMMAND_ACK")[-1].result == MAV.MAV_RESULT_DENIED


def test_request_message_and_capabilities():
    h = Harness()
    h.send(h.command(MAV.MAV_CMD_REQUEST_MESSAGE, MAV.MAVLINK_MSG_ID_AUTOPILOT_VERSION))
    msgs = h.take()
    assert h.of(msgs, "COMMAND_ACK")[0].result == MAV.MAV_RESULT_ACCEPTED
    av = h.of(msgs, "AUTOPILOT_VERSION")[0]
    assert av.capabilities & MAV.MAV_PROTOCOL_CAPABILITY_MISSION_INT and av.capabilities == CAPABILITIES
    h.send(h.command(MAV.MAV_CMD_REQUEST_MESSAGE, 12345))  # no such message: FAILED, as ArduCopter answers
    assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_FAILED


def test_available_modes_one_by_one_and_all():
    """The standard-modes protocol as QGC walks it: index 1, then 2..N; 0 asks for all."""
    h = Harness()
    h.send(h.command(MAV.MAV_CMD_REQUEST_MESSAGE, 435, 1))
    msgs = h.take()
    first = h.of(msgs, "AVAILABLE_MODES")[0]
    assert h.of(msgs, "COMMAND_ACK")[0].result == MAV.MAV_RESULT_ACCEPTED
    assert (first.number_modes, first.mode_index, first.custom_mode, first.mode_name) == (9, 1, 0, "STABILIZE")
    h.send(h.command(MAV.MAV_CMD_REQUEST_MESSAGE, 435, 0))
    every = h.of(h.take(), "AVAILABLE_MODES")
    assert [m.custom_mode for m in every] == [0, 2, 3, 4, 5, 6, 9, 16, 17]
    assert {m.mode_name: m.standard_mode for m in every}["AUTO"] == 6  # MAV_STANDARD_MODE_MISSION
    h.send(h.command(MAV.MAV_CMD_REQUEST_MESSAGE, 435, 10))
    assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_DENIED


def test_set_message_interval_changes_the_rate_on_that_link_only():
    h = Harness(n_links=2)
    h.send(h.command(MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAVLINK_MSG_ID_ATTITUDE, 20000))  # 50 Hz
    h.take()
    h.advance(1.0, flush_every_s=0.001)
    assert 48 <= len(h.of(h.take(0), "ATTITUDE")) <= 52
    assert 9 <= len(h.of(h.take(1), "ATTITUDE")) <= 11
    h.send(h.command(MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAVLINK_MSG_ID_ATTITUDE, -1))
    h.take()
    h.advance(0.5)
    assert h.of(h.take(0), "ATTITUDE") == []


def test_reposition_frame_check_and_guided_goto():
    h = Harness("hover50")
    bad = MAV.MAVLink_command_int_message(1, 1, MAV.MAV_FRAME_LOCAL_NED, MAV.MAV_CMD_DO_REPOSITION, 0, 0,
                                          -1, 1, 0, 0, 0, 0, 60)
    h.send(bad)
    assert h.of(h.take(), "COMMAND_ACK")[0].result == 9  # MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME
    g = h.sim.autopilot.local.ned_to_geodetic((10.0, 5.0, 0.0))
    ok = MAV.MAVLink_command_int_message(1, 1, MAV.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, MAV.MAV_CMD_DO_REPOSITION,
                                         0, 0, -1, 1, 0, float("nan"), int(g.lat_deg * 1e7),
                                         int(g.lon_deg * 1e7), 60)
    h.send(ok)
    assert h.of(h.take(), "COMMAND_ACK")[0].result == MAV.MAV_RESULT_ACCEPTED
    h.advance(15.0, flush_every_s=0.05)
    n, e, d = h.sim.state.pos_ned_m
    assert (n, e, d) == pytest.approx((10.0, 5.0, -60.0), abs=0.2)
