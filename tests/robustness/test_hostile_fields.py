"""Well-formed messages with hostile fields: every command param, setpoints, names, PARAM_SET."""

from __future__ import annotations

import math

import pytest

from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e

HOSTILE = (math.nan, math.inf, -math.inf, 3.0e38, -3.0e38)
COMMANDS = (MAV.MAV_CMD_COMPONENT_ARM_DISARM, MAV.MAV_CMD_DO_SET_MODE, MAV.MAV_CMD_NAV_TAKEOFF,
            MAV.MAV_CMD_MISSION_START, MAV.MAV_CMD_DO_REPOSITION, MAV.MAV_CMD_DO_CHANGE_SPEED,
            MAV.MAV_CMD_DO_SET_HOME, MAV.MAV_CMD_GET_HOME_POSITION, MAV.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
            MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAV_CMD_GET_MESSAGE_INTERVAL, MAV.MAV_CMD_REQUEST_MESSAGE,
            MAV.MAV_CMD_DO_SET_MISSION_CURRENT, MAV.MAV_CMD_USER_1, MAV.MAV_CMD_USER_2, 42424, 65535, 0)
# NAV_LAND, RTL and LOITER_UNLIM ignore their parameters (ArduPilot's semantics): they would
# rightly change the mode, so they are sent with hostile values in a separate test.
MODE_COMMANDS = (MAV.MAV_CMD_NAV_LAND, MAV.MAV_CMD_NAV_RETURN_TO_LAUNCH, MAV.MAV_CMD_NAV_LOITER_UNLIM)


def _storm(target, commands, use_int=False):
    """Each command with each hostile value in each parameter slot; every one must be answered."""
    c = target.client
    answered = sent = 0
    for cmd in commands:
        for slot in range(7):
            for v in HOSTILE:
                p = [0.0] * 7
                p[slot] = v
                sent += 1
                if use_int:
                    x = 2**31 - 1 if slot == 4 and not math.isnan(v) else 0
                    c.conn.mav.command_int_send(1, 1, 6, cmd, 0, 0, *p[:4], x, 0, p[6])
                else:
                    c.conn.mav.command_long_send(1, 1, cmd, 0, *p)
                ack = c.recv("COMMAND_ACK", 2.0, lambda m: m.command == cmd)
                answered += ack is not None
    return sent, answered


def test_every_command_param_nan_inf_huge(target):
    sent, answered = _storm(target, COMMANDS)
    assert answered == sent
    sent, answered = _storm(target, COMMANDS, use_int=True)
    assert answered == sent
    target.client.reset(2)  # MISSION_START with a valid p1 may have switched to AUTO: back to hover50
    target.check_healthy()


def test_mode_commands_with_hostile_params_are_still_answered(target):
    sent, answered = _storm(target, MODE_COMMANDS)
    assert answered == sent
    target.client.reset(2)
    target.check_healthy()


def test_wrong_targets_are_ignored(target):
    c = target.client
    for ts, tc in ((7, 1), (1, 77), (255, 0)):
        c.conn.mav.command_long_send(ts, tc, MAV.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 21196, 0, 0, 0, 0, 0)
        assert c.recv("COMMAND_ACK", 0.5) is None
        c.conn.mav.param_set_send(ts, tc, b"ANGLE_MAX", 5000, 9)
        c.conn.mav.mission_clear_all_send(ts, tc, 0)
    target.check_healthy()


def test_out_of_range_enums(target):
    c = target.client
    assert c.command(MAV.MAV_CMD_DO_SET_MODE, 1, 999) == MAV.MAV_RESULT_FAILED   # as ArduCopter (measured)
    assert c.command(MAV.MAV_CMD_DO_SET_MODE, 0, 4) == MAV.MAV_RESULT_DENIED  # no custom-mode flag
    assert c.command(MAV.MAV_CMD_DO_REPOSITION, -1, 1, 0, 0, 0, 0, 60, use_int=True, frame=200) == 9
    c.conn.mav.mission_count_send(1, 1, 3, 77)
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_UNSUPPORTED
    c.conn.mav.set_mode_send(1, 1, 4242)
    assert c.recv("COMMAND_ACK", 2.0, lambda m: m.command == 11).result == MAV.MAV_RESULT_DENIED
    c.conn.mav.mission_request_list_send(1, 1, 99)
    assert c.recv("MISSION_ACK", 2.0).type == MAV.MAV_MISSION_UNSUPPORTED
    target.check_healthy()


def test_setpoints_with_hostile_fields(target):
    c = target.client
    n = 0
    for field in range(11):
        for v in HOSTILE:
            vals = [0.0] * 11
            vals[field] = v
            # position (x, y, z), velocity (vx, vy, vz), accel ignored, yaw, yaw rate
            c.conn.mav.set_position_target_local_ned_send(0, 1, 1, 1, 0x0, *vals[:9], vals[9], vals[10])
            c.conn.mav.set_position_target_global_int_send(0, 1, 1, 6, 0x0, 546480560, 240619440, v,
                                                           v, v, v, 0, 0, 0, v, v)
            n += 2
    for x in (-32767, 32767, 0):
        c.conn.mav.manual_control_send(1, x, -x, x, x, 0)
    texts = []
    while (m := c.recv("STATUSTEXT", 0.3)) is not None:
        texts.append(m.text)
    assert any("Setpoint ignored" in t for t in texts)
    target.client.reset(2)
    target.check_healthy()


def test_param_names_of_16_characters_and_odd_bytes(target):
    c = target.client
    for raw in (b"ABCDEFGHIJKLMNOP", b"\xff\xfe\xfd\xfc\xfb\xfa\xf9\xf8\xf7\xf6\xf5\xf4\xf3\xf2\xf1\xf0",
                b"ANGLE\x00MAX", b"\x00", b"WPNAV_SPEED\xff"):
        c.conn.mav.param_set_send(1, 1, raw, 1.0, 9)
        c.conn.mav.param_request_read_send(1, 1, raw, -1)
    for idx in (-2, 9999, 32767):
        c.conn.mav.param_request_read_send(1, 1, b"", idx)
    target.check_healthy()


def test_param_set_every_parameter_to_nan_and_out_of_range(target):
    c = target.client
    echoed = 0
    base = target.baseline_params
    for name, value in base.items():
        for bad in (math.nan, math.inf, -3.0e38, 3.0e38):
            c.conn.mav.param_set_send(1, 1, name.encode(), bad, 9)
            m = c.recv("PARAM_VALUE", 2.0, lambda m: m.param_id == name)
            assert m is not None and m.param_value == value, name
            echoed += 1
    assert echoed == 4 * len(base)
    target.check_healthy()
