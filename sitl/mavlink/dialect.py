"""The MAVLink dialect: pymavlink's ``ardupilotmega`` (common.xml plus ArduPilot's).

We identify as ArduPilot (the one identity under which QGroundControl, MAVProxy,
MAVSDK and pymavlink all offer their full feature set to a copter), so
ArduPilot's dialect is the one whose
messages MAVProxy and Mission Planner may send us.  MAVLink 2 framing; every
parser is robust (bad bytes become ``BAD_DATA``, never an exception).
"""

from __future__ import annotations

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from sitl.mavlink import extra_messages

MAV = mavlink2
extra_messages.register()  # AVAILABLE_MODES, which the dialect lacks

# Identity: an ArduCopter quadrotor, system 1 component 1 (MAV_COMP_ID_AUTOPILOT1).
MAV_TYPE_QUADROTOR = MAV.MAV_TYPE_QUADROTOR
MAV_TYPE_ROCKET = MAV.MAV_TYPE_ROCKET
MAV_AUTOPILOT_ARDUPILOTMEGA = MAV.MAV_AUTOPILOT_ARDUPILOTMEGA
COMPONENT_AUTOPILOT = MAV.MAV_COMP_ID_AUTOPILOT1
#: The rocket's system id is the vehicle's plus this (101 for instance 0).
ROCKET_SYSID_OFFSET = 100

MAV_CMD_LAUNCH = MAV.MAV_CMD_USER_1  # 31010
MAV_CMD_RESET = MAV.MAV_CMD_USER_2   # 31011


class Codec(mavlink2.MAVLink):
    """pymavlink's MAVLink object with signature checking in the safe order.

    pymavlink records a stream's time stamp *before* it checks the signature, so
    one forged packet with a high time stamp would lock the real sender out as a
    "replay".  Here the signature is checked first; only a genuine packet moves
    the stream's time stamp.
    """

    def check_signature(self, msgbuf: bytearray, srcSystem: int, srcComponent: int) -> bool:
        import hashlib
        h = hashlib.new("sha256")
        h.update(self.signing.secret_key)
        h.update(msgbuf[:-6])
        if h.digest()[:6] != msgbuf[-6:]:
            return False
        tlow, thigh = self.mav_sign_unpacker.unpack(msgbuf[-12:-6])
        timestamp = tlow + (thigh << 32)
        key = (msgbuf[-13], srcSystem, srcComponent)
        last = self.signing.stream_timestamps.get(key)
        if last is not None and timestamp <= last:
            return False  # a replay, or out of order
        if last is None and timestamp + 6000 * 1000 < self.signing.timestamp:
            return False  # a new stream more than a minute in the past
        self.signing.stream_timestamps[key] = timestamp
        self.signing.timestamp = max(self.signing.timestamp, timestamp)
        return True


def new_codec(sysid: int, compid: int = COMPONENT_AUTOPILOT) -> Codec:
    """A MAVLink encoder/decoder with its own sequence numbers and signing state."""
    codec = Codec(None, srcSystem=sysid, srcComponent=compid, use_native=False)
    codec.robust_parsing = True
    return codec


def reset_parser(codec: "mavlink2.MAVLink") -> None:
    """Forget partial bytes: each UDP datagram is parsed on its own, so a truncated
    frame in one datagram cannot swallow the start of the next."""
    codec.buf = bytearray()
    codec.buf_index = 0
    codec.expected_length = MAV.HEADER_LEN_V1 + 2
    codec.have_prefix_error = False
