"""MAVLink FTP: sessions, reads, bursts, listings, CRC, refused writes, and the packed parameter file."""

from __future__ import annotations

import struct

import pytest
from mavlink_harness import Harness

from sitl.mavlink import param_pack
from sitl.mavlink.dialect import MAV
from sitl.mavlink.services.ftp import crc32_ardupilot

ACK, NAK = 128, 129


def _req(seq, session, opcode, data=b"", offset=0, size=None):
    body = struct.pack("<HBBBBBBI", seq, session, opcode, len(data) if size is None else size, 0, 0, 0, offset)
    return list((body + data).ljust(251, b"\0"))


def _ftp(h, *args, **kw):
    h.send(MAV.MAVLink_file_transfer_protocol_message(0, 1, 1, _req(*args, **kw)))
    out = []
    for m in h.of(h.take(), "FILE_TRANSFER_PROTOCOL"):
        p = bytes(m.payload)
        seq, session, opcode, size, req_op, burst, _pad, offset = struct.unpack_from("<HBBBBBBI", p)
        out.append((seq, session, opcode, req_op, burst, offset, p[12:12 + size]))
    return out


def _download(h, path, session=0, chunk=239):
    (open_reply,) = _ftp(h, 1, session, 4, path.encode())
    assert open_reply[2] == ACK, open_reply
    size = struct.unpack("<I", open_reply[6])[0]
    data, offset, seq = b"", 0, 2
    while True:
        replies = _ftp(h, seq, session, 15, offset=offset, size=chunk)
        seq += 1
        if replies[-1][2] == NAK:
            assert replies[-1][6][0] == 6  # EOF
            break
        for r in replies:
            assert r[5] == len(data)  # in order, contiguous
            data += r[6]
        offset = len(data)
        if replies[-1][4] and len(replies[-1][6]) < chunk:
            break
    assert _ftp(h, seq, session, 1)[0][2] == ACK  # TerminateSession
    assert len(data) == size
    return data


def test_param_pck_holds_every_parameter_with_its_type_and_value():
    h = Harness()
    h.sim.params.set("WPNAV_SPEED", 777)
    entries, total = param_pack.unpack(_download(h, "@PARAM/param.pck?withdefaults=1"))
    reg = h.sim.params
    assert total == len(reg) and [e[0] for e in entries] == list(reg.names)
    by_name = {e[0]: e for e in entries}
    assert by_name["ANGLE_MAX"][1:3] == (2, 3000)  # INT16
    assert by_name["WPNAV_SPEED"][2] == pytest.approx(777.0) and by_name["WPNAV_SPEED"][3] == pytest.approx(1000.0)
    assert by_name["ANGLE_MAX"][3] is None  # a default equal to the value is left out


def test_param_pck_start_and_count_and_the_rest_of_the_files():
    h = Harness()
    entries, total = param_pack.unpack(_download(h, "@PARAM/param.pck?start=10&count=5", chunk=80))
    assert [e[0] for e in entries] == list(h.sim.params.names[10:15]) and total == len(h.sim.params)
    parm = _download(h, "/params.parm", session=2).decode()
    assert "ANGLE_MAX 3000\n" in parm and parm.count("\n") == len(h.sim.params)
    assert _download(h, "/mission.waypoints").startswith(b"QGC WPL 110")


def test_read_file_crc_and_listing():
    h = Harness()
    _ftp(h, 1, 3, 4, b"/params.parm")
    whole = b""
    seq = 2
    while True:
        (r,) = _ftp(h, seq, 3, 5, offset=len(whole), size=100)
        seq += 1
        if r[2] == NAK:
            break
        assert r[0] == seq and r[3] == 5  # reply seq = request seq + 1, req_opcode echoed
        whole += r[6]
    (crc,) = _ftp(h, seq, 3, 14, b"/params.parm")
    assert struct.unpack("<I", crc[6])[0] == crc32_ardupilot(whole)
    (listing,) = _ftp(h, 20, 0, 3, b"/")
    names = listing[6].split(b"\0")
    # ArduPilot lists no virtual directory at the root (measured), but reads @PARAM when asked
    assert b"D@PARAM" not in names and any(n.startswith(b"Fparams.parm\t") for n in names)
    (inside,) = _ftp(h, 21, 0, 3, b"@PARAM")
    assert inside[6].startswith(b"Fparam.pck\t")
    assert _ftp(h, 22, 0, 3, b"/", offset=50)[0][2] == NAK  # past the last entry: EOF


@pytest.mark.parametrize("opcode", [6, 7, 8, 9, 10, 11, 12, 13])
def test_writes_are_refused_and_unknown_opcodes_too(opcode):
    h = Harness()
    (r,) = _ftp(h, 5, 0, opcode, b"/x")
    assert (r[2], r[3], r[6][0]) == (NAK, opcode, 9)  # FileProtected
    (u,) = _ftp(h, 6, 0, 77)
    assert (u[2], u[6][0]) == (NAK, 7)  # UnknownCommand


def test_sessions_are_bounded_and_reads_need_one():
    h = Harness()
    assert _ftp(h, 1, 9, 5, offset=0, size=10)[0][6][0] == 4  # no such session
    for s in range(4):
        assert _ftp(h, 1, s, 4, b"/params.parm")[0][2] == ACK
    assert _ftp(h, 1, 4, 4, b"/params.parm")[0][6][0] == 5  # no sessions left
    assert _ftp(h, 2, 0, 2)[0][2] == ACK  # ResetSessions
    assert _ftp(h, 1, 4, 4, b"/params.parm")[0][2] == ACK


def test_pack_round_trip():
    entries = [("ABC_ONE", 1, -5, -5), ("ABC_TWO", 4, 1.5, 2.0), ("B", 3, 70000, 0)]
    got, total = param_pack.unpack(param_pack.pack(entries, with_defaults=True))
    assert total == 3 and got == [("ABC_ONE", 1, -5, None), ("ABC_TWO", 4, 1.5, 2.0), ("B", 3, 70000, 0)]
    with pytest.raises(ValueError, match="bad magic"):
        param_pack.unpack(b"\0\0\0\0\0\0")
