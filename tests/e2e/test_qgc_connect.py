"""QGroundControl's initial connect, replayed from its source (InitialConnectStateMachine and the APM
setup pages): every step completes with full capability and nothing that would raise a popup."""

from __future__ import annotations

import struct

import pytest

from sitl.mavlink import param_pack
from sitl.mavlink.client import VehicleClient
from sitl.mavlink.dialect import MAV

pytestmark = pytest.mark.e2e

QGC_SYSID, QGC_COMPID = 255, 190
#: What QGC asks for at HEARTBEAT (APMFirmwarePlugin::initializeVehicle): stream, rate.
STREAMS = [(MAV.MAV_DATA_STREAM_RAW_SENSORS, 2), (MAV.MAV_DATA_STREAM_EXTENDED_STATUS, 2),
           (MAV.MAV_DATA_STREAM_RC_CHANNELS, 2), (MAV.MAV_DATA_STREAM_POSITION, 3), (MAV.MAV_DATA_STREAM_EXTRA1, 10),
           (MAV.MAV_DATA_STREAM_EXTRA2, 10), (MAV.MAV_DATA_STREAM_EXTRA3, 3)]
#: Parameters the APM frame, radio and sensors pages read (a missing one is the "missing" popup).
SETUP_PARAMS = ["FRAME_CLASS", "FRAME_TYPE", "RCMAP_ROLL", "RCMAP_PITCH", "RCMAP_YAW", "RCMAP_THROTTLE",
                *[f"COMPASS_{x}" for x in ("DEV_ID", "USE", "OFS_X", "OFS_Y", "OFS_Z", "DEV_ID2", "USE2", "OFS2_X",
                                           "OFS2_Y", "OFS2_Z", "DEV_ID3", "USE3", "OFS3_X", "OFS3_Y", "OFS3_Z")],
                "INS_ACCOFFS_X", "INS_ACCOFFS_Y", "INS_ACCOFFS_Z"]


def _command(c, cmd, *p, timeout_s=1.2):
    p = list(p) + [0.0] * (7 - len(p))
    c.conn.mav.command_long_send(1, 1, cmd, 0, *p)
    ack = c.recv("COMMAND_ACK", timeout_s, lambda m: m.command == cmd)
    assert ack is not None, f"no COMMAND_ACK for {cmd} within {timeout_s} s"
    return ack.result


def _ftp(c, seq, session, opcode, data=b"", offset=0, size=None):
    body = struct.pack("<HBBBBBBI", seq, session, opcode, len(data) if size is None else size, 0, 0, 0, offset)
    c.conn.mav.file_transfer_protocol_send(0, 1, 1, list((body + data).ljust(251, b"\0")))


def _ftp_reply(c, timeout_s=1.0):
    m = c.recv("FILE_TRANSFER_PROTOCOL", timeout_s, lambda m: m.target_system == QGC_SYSID)
    assert m is not None, "no FTP reply"
    p = bytes(m.payload)
    seq, session, opcode, size, req, burst, _, offset = struct.unpack_from("<HBBBBBBI", p)
    return opcode, req, burst, offset, p[12:12 + size]


def _download_params(c) -> bytes:
    _ftp(c, 0, 0, 2)  # ResetSessions, as QGC's FTPManager starts
    assert _ftp_reply(c)[0] == 128
    _ftp(c, 1, 0, 4, b"@PARAM/param.pck?withdefaults=1")
    op, _req, _b, _o, data = _ftp_reply(c, 1.0)  # QGC gives the open one second, no retry
    assert op == 128
    size = struct.unpack("<I", data)[0]
    got, seq = b"", 2
    while len(got) < size:
        _ftp(c, seq, 0, 15, offset=len(got), size=239)
        seq += 1
        while True:
            op, req, burst, offset, data = _ftp_reply(c)
            if op == 129:
                break
            assert offset == len(got)
            got += data
            if burst:
                break
        if op == 129:
            break
    _ftp(c, seq, 0, 1)
    return got


def test_qgc_initial_connect_completes_without_a_popup(simulator):
    c = simulator("--scenario", "ground", speedup="1")
    c.close()
    c = VehicleClient(c.url, source_system=QGC_SYSID, source_component=QGC_COMPID)
    texts: list = []
    c.on_message = lambda m: texts.append(m) if m.get_type() == "STATUSTEXT" else None
    first = c.wait_heartbeat(15.0)
    try:
        # MAVLink 2 from the first packet: QGC then talks MAVLink 2 (GeoFence and Rally need it).
        assert first.get_msgbuf()[0] == 0xFD
        for stream, rate in STREAMS:
            c.conn.mav.request_data_stream_send(1, 1, stream, rate, 1)
        assert _command(c, MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAVLINK_MSG_ID_HOME_POSITION, 1e6) == 0
        assert _command(c, MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAVLINK_MSG_ID_EXTENDED_SYS_STATE, 1e6) == 0

        # State 0: AUTOPILOT_VERSION with full capability.
        assert _command(c, MAV.MAV_CMD_REQUEST_MESSAGE, MAV.MAVLINK_MSG_ID_AUTOPILOT_VERSION) == 0
        av = c.recv("AUTOPILOT_VERSION", 1.0)
        need = (MAV.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | MAV.MAV_PROTOCOL_CAPABILITY_MISSION_INT
                | MAV.MAV_PROTOCOL_CAPABILITY_COMMAND_INT | MAV.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
                | MAV.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY | MAV.MAV_PROTOCOL_CAPABILITY_FTP)
        assert av is not None and av.capabilities & need == need

        # State 1: AVAILABLE_MODES, one index at a time.
        assert _command(c, MAV.MAV_CMD_REQUEST_MESSAGE, 435, 1) == 0
        m1 = c.recv("AVAILABLE_MODES", 1.0)
        assert m1 is not None
        names = [m1.mode_name]
        for i in range(2, m1.number_modes + 1):
            assert _command(c, MAV.MAV_CMD_REQUEST_MESSAGE, 435, i) == 0
            names.append(c.recv("AVAILABLE_MODES", 1.0).mode_name)
        assert {"GUIDED", "AUTO", "LOITER", "RTL", "LAND"} <= set(names)

        # State 2: component metadata refused at once (FAILED, as ArduCopter 4.7 answers, measured):
        # QGC uses its built-in metadata.
        for msg_id in (397, 395):  # COMPONENT_METADATA, COMPONENT_INFORMATION
            assert _command(c, MAV.MAV_CMD_REQUEST_MESSAGE, msg_id) == MAV.MAV_RESULT_FAILED

        # State 3: the parameters over FTP; every parameter the setup pages read exists, set up.
        entries, total = param_pack.unpack(_download_params(c))
        assert len(entries) == total
        p = {e[0]: e[2] for e in entries}
        missing = [n for n in SETUP_PARAMS if n not in p]
        for ch in (int(p["RCMAP_ROLL"]), int(p["RCMAP_PITCH"]), int(p["RCMAP_YAW"]), int(p["RCMAP_THROTTLE"])):
            missing += [n for n in (f"RC{ch}_MIN", f"RC{ch}_MAX", f"RC{ch}_TRIM") if n not in p]
            assert (p[f"RC{ch}_MIN"], p[f"RC{ch}_MAX"], p[f"RC{ch}_TRIM"]) != (1100, 1900, 1500)  # calibrated
        assert not missing, f"QGC would say 'Parameters are missing from firmware': {missing}"
        assert p["FRAME_CLASS"] != 0 and all(p[f"RCMAP_{a}"] > 0 for a in ("ROLL", "PITCH", "YAW", "THROTTLE"))
        assert p["COMPASS_USE"] == 1 and p["COMPASS_DEV_ID"] != 0
        assert any(p[f"COMPASS_OFS_{a}"] != 0 for a in "XYZ") and any(p[f"INS_ACCOFFS_{a}"] != 0 for a in "XYZ")

        # States 4-6: mission, fence and rally download with MISSION_REQUEST_INT.
        for mtype in (0, 1, 2):
            c.conn.mav.mission_request_list_send(1, 1, mtype)
            count = c.recv("MISSION_COUNT", 1.5, lambda m: m.mission_type == mtype)
            assert count is not None
            for seq in range(count.count):
                c.conn.mav.mission_request_int_send(1, 1, seq, mtype)
                assert c.recv("MISSION_ITEM_INT", 0.25, lambda m: m.seq == seq) is not None
            c.conn.mav.mission_ack_send(1, 1, MAV.MAV_MISSION_ACCEPTED, mtype)

        # Nothing of severity ERROR or worse (other than PreArm) came: no critical-message popup.
        c.recv("NO_SUCH_MESSAGE", 1.0)  # a second more of whatever comes
        assert texts is not None
        bad = [t.text for t in texts if t.severity <= MAV.MAV_SEVERITY_ERROR and "PreArm" not in t.text]
        assert not bad, bad
        # And the fence is reported present, disabled and healthy (no "fence breach" on connect).
        st = c.recv("SYS_STATUS", 2.0)
        g = MAV.MAV_SYS_STATUS_GEOFENCE
        assert (st.onboard_control_sensors_present & g, st.onboard_control_sensors_enabled & g,
                st.onboard_control_sensors_health & g) == (g, 0, g)
    finally:
        c.close()
