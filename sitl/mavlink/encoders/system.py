"""System messages: home, time, identity and capabilities, the modes, and the energy values.

AUTOPILOT_VERSION reports what ArduCopter 4.7 reports (measured) of what this vehicle does
(MISSION_FLOAT and _INT, COMMAND_INT, MAVLINK2, PARAM_FLOAT, the SET_POSITION_TARGET messages,
FENCE and RALLY, FTP): what QGC and MAVSDK check before they use a protocol.  AVAILABLE_MODES
lists the flight modes flown here with their ArduCopter numbers and, where one exists, the standard mode they are.

Energy goes out as NAMED_VALUE_FLOAT, readable without a dialect
(``messages['NAMED_VALUE_FLOAT[E_TOT]']`` in pymavlink, ``graph
NAMED_VALUE_FLOAT[E_TOT].value`` in MAVProxy)::

    E_KIN   kinetic energy ½ m v² (J)
    E_POT   potential energy m g h, h above home (J)
    E_ROT   rotational energy ½ ωᵀ I ω (J)
    E_TOT   their sum (J)
    E_SPEC  E_TOT / m (J/kg), the quantity the study's Table 7 prints
"""

from __future__ import annotations

from typing import Any, Protocol

from sitl.autopilot.modes import MODE_CLASSES, ModeId
from sitl.mavlink import extra_messages as X
from sitl.mavlink.dialect import MAV as M
from sitl.mavlink.encoders.fields import deg_e7, i32
from sitl.mavlink.services.service import Context
from sitl.physics.energy import Energy

# ArduCopter 4.7's bits (measured), less those of what we do not do (compass calibration, flight
# termination, SET_ATTITUDE_TARGET, terrain).  It does not set PARAM_ENCODE_C_CAST although it
# C-casts its integers into PARAM_VALUE's float, and neither do we: clients know ArduPilot does.
CAPABILITIES = (M.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | M.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_INT | M.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | M.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
                | M.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
                | M.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE | M.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
                | M.MAV_PROTOCOL_CAPABILITY_FTP)
#: 4.6.0, official (the major.minor.patch.type bytes QGC decodes).
FLIGHT_SW_VERSION = 0x040600FF
ENERGY_ID = M.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT
#: ArduCopter modes that are a standard mode (MAV_STANDARD_MODE), for AVAILABLE_MODES.
STANDARD_MODES = {ModeId.LOITER: X.STANDARD_MODE_POSITION_HOLD, ModeId.ALT_HOLD: X.STANDARD_MODE_ALTITUDE_HOLD,
                  ModeId.RTL: X.STANDARD_MODE_SAFE_RECOVERY, ModeId.AUTO: X.STANDARD_MODE_MISSION,
                  ModeId.LAND: X.STANDARD_MODE_LAND}


def home_position(ctx: Context) -> Any:
    v = ctx.vehicle
    h = v.home_ned_m
    g = v.local.ned_to_geodetic(h)
    return M.MAVLink_home_position_message(deg_e7(g.lat_deg), deg_e7(g.lon_deg), i32(g.alt_m * 1000),
                                           h[0], h[1], h[2], (1, 0, 0, 0), 0.0, 0.0, 0.0, ctx.sim_us)


def system_time(ctx: Context) -> Any:
    return M.MAVLink_system_time_message(ctx.unix_us, ctx.time_boot_ms)


def autopilot_version(ctx: Context) -> Any:
    return M.MAVLink_autopilot_version_message(CAPABILITIES, FLIGHT_SW_VERSION, 0, 0, 0, [0] * 8, [0] * 8,
                                               [0] * 8, 0, 0, ctx.sysid)


class Stamped(Protocol):
    """What a message needs of its context for its time stamp (a Context has it)."""

    @property
    def time_boot_ms(self) -> int: ...


def named_float(ctx: Stamped, name: str, value: float) -> Any:
    """A NAMED_VALUE_FLOAT (name ≤ 10 characters)."""
    return M.MAVLink_named_value_float_message(ctx.time_boot_ms, name.encode("ascii")[:10], float(value))


def energy_messages(ctx: Stamped, e: Energy) -> list[Any]:
    """The energy as NAMED_VALUE_FLOATs: E_KIN, E_POT, E_ROT, E_TOT (J), E_SPEC (J/kg)."""
    return [named_float(ctx, n, v) for n, v in (("E_KIN", e.kinetic_j), ("E_POT", e.potential_j),
                                                 ("E_ROT", e.rotational_j), ("E_TOT", e.total_j),
                                                 ("E_SPEC", e.specific_j_per_kg))]


def energy(ctx: Context) -> list[Any]:
    return energy_messages(ctx, ctx.vehicle.energy())


def available_modes(index: int) -> list[Any]:
    """AVAILABLE_MODES for mode ``index`` (1-based), every mode for 0, nothing for a bad index."""
    modes = sorted(MODE_CLASSES)
    n = len(modes)
    chosen = range(1, n + 1) if index == 0 else ([index] if 1 <= index <= n else [])
    return [X.AvailableModes(n, i, STANDARD_MODES.get(modes[i - 1], X.STANDARD_MODE_NON_STANDARD),
                             int(modes[i - 1]), 0, modes[i - 1].name.encode("ascii").ljust(35, b"\0"))
            for i in chosen]

