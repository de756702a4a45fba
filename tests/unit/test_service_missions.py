"""MAVLink the mission service, with in-memory links and a manual clock: no sockets, no sleeps."""

from __future__ import annotations

import pytest
from mavlink_harness import Harness
from mavlink_harness import mission_item as _item
from mavlink_harness import upload as _upload

from sitl.mavlink.dialect import MAV
from sitl.mavlink.services.mission import RETRIES


def test_mission_upload_download_and_home_slot():
    h = Harness()
    items = [_item(0, frame=0, lat=54.648056, lon=24.061944, alt=46.0, current=1),
             _item(1, 22, alt=30.0, lat=0, lon=0), _item(2), _item(3, 20, frame=2, lat=0, lon=0, alt=0)]
    acks = _upload(h, items)
    assert acks[-1].type == MAV.MAV_MISSION_ACCEPTED and len(h.sim.autopilot.mission.items) == 4
    # Download in any order.
    h.send(MAV.MAVLink_mission_request_list_message(1, 1, 0))
    assert h.of(h.take(), "MISSION_COUNT")[0].count == 4
    for seq in (2, 0, 3, 1):
        h.send(MAV.MAVLink_mission_request_int_message(1, 1, seq, 0))
        got = h.of(h.take(), "MISSION_ITEM_INT")[0]
        assert got.seq == seq and got.command == items[seq].command
    h.send(MAV.MAVLink_mission_request_int_message(1, 1, 9, 0))
    assert h.of(h.take(), "MISSION_ACK")[0].type == MAV.MAV_MISSION_INVALID_SEQUENCE


def test_upload_out_of_order_item_is_answered_invalid_sequence_and_the_transfer_goes_on():
    # ArduCopter's MissionItemProtocol, measured: an item that is not the one asked for gets
    # MISSION_ACK INVALID_SEQUENCE, and the vehicle waits for the right one (asked again each second).
    h = Harness()
    h.send(MAV.MAVLink_mission_count_message(1, 1, 2, 0))
    h.take()
    h.send(_item(1))
    msgs = h.take()
    assert [a.type for a in h.of(msgs, "MISSION_ACK")] == [MAV.MAV_MISSION_INVALID_SEQUENCE]
    assert not h.of(msgs, "MISSION_REQUEST")
    h.send(_item(0))
    assert [r.seq for r in h.of(h.take(), "MISSION_REQUEST")] == [1]
    h.send(_item(0))  # a duplicate of what we have
    assert [a.type for a in h.of(h.take(), "MISSION_ACK")] == [MAV.MAV_MISSION_INVALID_SEQUENCE]
    h.send(_item(1))
    assert [a.type for a in h.of(h.take(), "MISSION_ACK")] == [MAV.MAV_MISSION_ACCEPTED]


def test_upload_timeout_retries_then_gives_up_and_keeps_the_old_mission():
    h = Harness()
    _upload(h, [_item(0), _item(1)])
    old = list(h.sim.autopilot.mission.items)
    h.send(MAV.MAVLink_mission_count_message(1, 1, 3, 0))
    h.take()
    h.send(_item(0))
    h.take()
    h.advance(1.1 * (RETRIES + 1), flush_every_s=0.05)  # the client vanished: a request a second, 8 s
    msgs = h.take()
    assert len(h.of(msgs, "MISSION_REQUEST")) == RETRIES
    assert h.of(msgs, "MISSION_ACK")[0].type == MAV.MAV_MISSION_OPERATION_CANCELLED
    assert any(s.text == "Mission upload timeout" for s in h.of(msgs, "STATUSTEXT"))   # ArduCopter's words
    assert h.sim.autopilot.mission.items == old


@pytest.mark.parametrize("count,result", [(0, MAV.MAV_MISSION_ACCEPTED), (65535, MAV.MAV_MISSION_NO_SPACE)])
def test_upload_count_edges(count, result):
    h = Harness()
    _upload(h, [_item(0), _item(1)])
    h.send(MAV.MAVLink_mission_count_message(1, 1, count, 0))
    assert h.of(h.take(), "MISSION_ACK")[0].type == result
    assert len(h.sim.autopilot.mission.items) == (0 if count == 0 else 2)


def test_bad_item_and_early_ack_keep_the_old_mission():
    h = Harness()
    _upload(h, [_item(0), _item(1)])
    h.send(MAV.MAVLink_mission_count_message(1, 1, 2, 0))
    h.take()
    h.send(_item(0, lat=95.0))
    assert h.of(h.take(), "MISSION_ACK")[0].type == MAV.MAV_MISSION_INVALID_PARAM5_X
    h.send(MAV.MAVLink_mission_count_message(1, 1, 3, 0))
    h.send(_item(0))
    h.send(MAV.MAVLink_mission_ack_message(1, 1, MAV.MAV_MISSION_ACCEPTED, 0))  # before the end
    assert any("cancelled" in s.text for s in h.of(h.take(), "STATUSTEXT"))
    assert len(h.sim.autopilot.mission.items) == 2


def test_fence_and_rally_are_stored_separately():
    h = Harness()
    _upload(h, [_item(0), _item(1)])
    h.send(MAV.MAVLink_mission_count_message(1, 1, 1, MAV.MAV_MISSION_TYPE_FENCE))
    h.take()
    fence = MAV.MAVLink_mission_item_int_message(1, 1, 0, 5, 5003, 0, 1, 4, 0, 0, 0, 546480000, 240610000, 0,
                                                 MAV.MAV_MISSION_TYPE_FENCE)
    h.send(fence)
    assert h.of(h.take(), "MISSION_ACK")[0].mission_type == MAV.MAV_MISSION_TYPE_FENCE
    assert len(h.vehicle.ports.missions.items(MAV.MAV_MISSION_TYPE_FENCE)) == 1
    assert len(h.sim.autopilot.mission.items) == 2


def test_a_partial_write_replaces_only_its_items():
    h = Harness()
    _upload(h, [_item(0), _item(1, alt=20.0), _item(2, alt=30.0), _item(3, alt=40.0)])
    h.send(MAV.MAVLink_mission_write_partial_list_message(1, 1, 1, 2, 0))
    req = h.of(h.take(), "MISSION_REQUEST")
    assert [r.seq for r in req] == [1]
    h.send(_item(1, alt=21.0))
    assert [r.seq for r in h.of(h.take(), "MISSION_REQUEST")] == [2]
    h.send(_item(2, alt=31.0))
    assert h.of(h.take(), "MISSION_ACK")[0].type == MAV.MAV_MISSION_ACCEPTED
    assert [i.z for i in h.sim.autopilot.mission.items] == [20.0, 21.0, 31.0, 40.0]


def test_a_partial_write_outside_the_list_is_refused():
    h = Harness()
    _upload(h, [_item(0), _item(1)])
    h.send(MAV.MAVLink_mission_write_partial_list_message(1, 1, 1, 5, 0))
    msgs = h.take()
    assert h.of(msgs, "MISSION_ACK")[0].type == MAV.MAV_MISSION_INVALID_SEQUENCE
    assert any("Partial mission write" in t.text for t in h.of(msgs, "STATUSTEXT"))
    assert len(h.sim.autopilot.mission.items) == 2
