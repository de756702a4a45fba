"""A message ArduPilot's ground stations use that pymavlink's ardupilotmega dialect lacks.

* AVAILABLE_MODES (435, the standard-modes protocol): QGroundControl asks for
  it (REQUEST_MESSAGE, param2 = the mode index, 0 for all) to list a vehicle's
  modes;

(PROTOCOL_VERSION, 300, is not sent: ArduCopter 4.7 answers MAV_CMD_REQUEST_PROTOCOL_VERSION with
UNSUPPORTED, measured, and so does this vehicle.)

They are written in the shape pymavlink's generator gives its classes, with
the CRC extras of their message definitions (134 and 217, computed from the
fields as mavgen does), and registered with the dialect so our own parser
(and every in-process pymavlink client) decodes them.
"""

from __future__ import annotations

import struct

from pymavlink.dialects.v20 import ardupilotmega as _mav

MSG_ID_AVAILABLE_MODES = 435
#: MAV_STANDARD_MODE values, and MAV_MODE_PROPERTY bits.
STANDARD_MODE_NON_STANDARD, STANDARD_MODE_POSITION_HOLD, STANDARD_MODE_ORBIT = 0, 1, 2
STANDARD_MODE_CRUISE, STANDARD_MODE_ALTITUDE_HOLD, STANDARD_MODE_SAFE_RECOVERY = 3, 4, 5
STANDARD_MODE_MISSION, STANDARD_MODE_LAND, STANDARD_MODE_TAKEOFF = 6, 7, 8
MODE_PROPERTY_ADVANCED, MODE_PROPERTY_NOT_USER_SELECTABLE = 1, 2


class AvailableModes(_mav.MAVLink_message):
    """AVAILABLE_MODES: one of the vehicle's flight modes."""

    id = MSG_ID_AVAILABLE_MODES
    msgname = "AVAILABLE_MODES"
    fieldnames = ["number_modes", "mode_index", "standard_mode", "custom_mode", "properties", "mode_name"]
    ordered_fieldnames = ["custom_mode", "properties", "number_modes", "mode_index", "standard_mode", "mode_name"]
    fieldtypes = ["uint8_t", "uint8_t", "uint8_t", "uint32_t", "uint32_t", "char"]
    fielddisplays_by_name: dict[str, str] = {"properties": "bitmask"}
    fieldenums_by_name: dict[str, str] = {}
    fieldunits_by_name: dict[str, str] = {}
    native_format = bytearray(b"<IIBBBc")
    orders = [2, 3, 4, 0, 1, 5]
    lengths = [1, 1, 1, 1, 1, 1]
    array_lengths = [0, 0, 0, 0, 0, 35]
    crc_extra = 134
    unpacker = struct.Struct("<IIBBB35s")
    instance_field = None
    instance_offset = -1

    def __init__(self, number_modes: int, mode_index: int, standard_mode: int, custom_mode: int,
                 properties: int, mode_name: bytes) -> None:
        _mav.MAVLink_message.__init__(self, AvailableModes.id, AvailableModes.msgname)
        self._fieldnames = AvailableModes.fieldnames
        self._instance_field = AvailableModes.instance_field
        self._instance_offset = AvailableModes.instance_offset
        self.number_modes = number_modes
        self.mode_index = mode_index
        self.standard_mode = standard_mode
        self.custom_mode = custom_mode
        self.properties = properties
        self._mode_name_raw = mode_name
        self.mode_name = mode_name.split(b"\x00", 1)[0].decode("ascii", errors="replace")

    def pack(self, mav, force_mavlink1: bool = False) -> bytes:
        return self._pack(mav, self.crc_extra, self.unpacker.pack(
            self.custom_mode, self.properties, self.number_modes, self.mode_index, self.standard_mode,
            self._mode_name_raw), force_mavlink1=force_mavlink1)


def register() -> None:
    """Let pymavlink's ardupilotmega parser decode it."""
    _mav.mavlink_map.setdefault(AvailableModes.id, AvailableModes)
