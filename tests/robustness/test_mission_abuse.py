"""The mission protocol abused: odd counts, out of order, duplicates, early ACKs, vanishing clients."""

from __future__ import annotations

import time

import pytest

from sitl.mavlink.client import mission_item
from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e


def _item(seq):
    return mission_item(seq, 3, 16, lat_deg=54.6483, lon_deg=24.0622, alt_m=40.0 + seq)


def _send_item(target, seq):
    it = _item(seq)
    it.target_system, it.target_component = 1, 1
    target.client.conn.mav.send(it)


def test_count_65535_is_refused(target):
    c = target.client
    c.conn.mav.mission_count_send(1, 1, 65535, 0)
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_NO_SPACE
    target.check_healthy()


def test_count_0_clears_then_reupload(target):
    c = target.client
    c.conn.mav.mission_count_send(1, 1, 0, 0)
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_ACCEPTED
    assert target.mission() == []
    target.upload_reference_mission()  # a valid transfer puts it back
    target.check_healthy()


def test_out_of_order_and_duplicate_items(target):
    # As ArduCopter's MissionItemProtocol (measured): an item that is not the one asked for is answered
    # MISSION_ACK INVALID_SEQUENCE, and the vehicle keeps waiting for the one it asked for.
    c = target.client
    c.conn.mav.mission_count_send(1, 1, 3, 0)
    assert c.recv("MISSION_REQUEST", 2.0).seq == 0
    _send_item(target, 2)  # out of order
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_INVALID_SEQUENCE
    _send_item(target, 0)
    assert c.recv("MISSION_REQUEST", 2.0, lambda m: m.seq == 1) is not None
    _send_item(target, 0)  # a duplicate
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_INVALID_SEQUENCE
    _send_item(target, 1)
    _send_item(target, 1)  # a duplicate again
    _send_item(target, 2)
    acks = []
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        m = c.recv(["MISSION_ACK", "MISSION_REQUEST"], 0.3)
        if m is not None and m.get_type() == "MISSION_ACK":
            acks.append(m.type)
    assert acks == [MAV.MAV_MISSION_INVALID_SEQUENCE, MAV.MAV_MISSION_ACCEPTED]
    assert [s[0] for s in target.mission()] == [0, 1, 2]
    target.upload_reference_mission()
    target.check_healthy()


def test_ack_before_the_end_keeps_the_old_mission(target):
    c = target.client
    c.conn.mav.mission_count_send(1, 1, 4, 0)
    c.recv("MISSION_REQUEST", 2.0)
    _send_item(target, 0)
    c.conn.mav.mission_ack_send(1, 1, MAV.MAV_MISSION_ACCEPTED, 0)
    assert "cancelled" in c.recv("STATUSTEXT", 2.0).text
    target.check_healthy()


def test_client_vanishes_mid_upload(target):
    c = target.client
    c.conn.mav.mission_count_send(1, 1, 5, 0)
    c.recv("MISSION_REQUEST", 2.0)
    _send_item(target, 0)
    # Gone.  The vehicle asks for item 1 again every second and gives up after 8 s, as ArduCopter.
    requests = 0
    ack = None
    end = time.monotonic() + 12.0
    while time.monotonic() < end and ack is None:
        m = c.recv(["MISSION_REQUEST", "MISSION_ACK"], 1.0)
        if m is None:
            continue
        if m.get_type() == "MISSION_ACK":
            ack = m
        elif m.seq == 1:
            requests += 1
    assert ack is not None and ack.type == MAV.MAV_MISSION_OPERATION_CANCELLED
    assert requests >= 6
    target.check_healthy()  # the old mission stays


def test_client_vanishes_mid_download(target):
    c = target.client
    c.conn.mav.mission_request_list_send(1, 1, 0)
    assert c.recv("MISSION_COUNT", 2.0).count == 3
    c.conn.mav.mission_request_int_send(1, 1, 0, 0)
    assert c.recv("MISSION_ITEM_INT", 2.0).seq == 0
    # Gone for 4 s of the vehicle's time (past its 3 s idle limit): the download is dropped quietly,
    # nothing about it is sent unasked (a download is driven by its client, as ArduPilot's is).
    unasked = []
    start_ms = now_ms = None
    deadline = time.monotonic() + 30.0  # bounds the wait; measures nothing
    while start_ms is None or now_ms - start_ms < 4000:
        m = c.recv(["ATTITUDE", "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_ACK", "MISSION_COUNT"], 5.0)
        assert m is not None and time.monotonic() < deadline, "the link went silent"
        if m.get_type() == "ATTITUDE":
            now_ms = m.time_boot_ms
            start_ms = now_ms if start_ms is None else start_ms
        else:
            unasked.append(m.get_type())
    assert unasked == []
    # The same client starts again and gets the whole mission.
    assert [i.seq for i in c.download_mission()] == [0, 1, 2]
    target.check_healthy()
