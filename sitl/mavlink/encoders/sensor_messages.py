"""Sensor messages: the IMU, the barometer, the GPS and the compass as the vehicle reads them.

They report the sensors' readings (:mod:`sitl.physics.sensors`, with the
SIM_* errors), not the truth.  RAW_IMU and SCALED_IMU2 carry the accelerometer
in milli-g, the gyro in mrad/s and the compass in milligauss (ArduPilot's
scaling); HIGHRES_IMU the same in SI units with the barometer.  Pressure and
temperature are the ISA (:mod:`sitl.physics.atmosphere`) at the barometer's
altitude; with the barometer disabled SCALED_PRESSURE is not sent.
GPS_RAW_INT is the GPS's latest solution (no fix when it is off or jammed).
WIND is the air where the vehicle is.
"""

from __future__ import annotations

import math
from typing import Any

from sitl.core.frames import ned_to_body
from sitl.mavlink.dialect import MAV as M
from sitl.mavlink.encoders.fields import deg_e7, heading_cdeg, i16, i32, u16
from sitl.mavlink.services.service import Context
from sitl.physics import atmosphere

#: Earth's field at the default home, roughly (gauss, NED): 0.17 north, 0.48 down.
MAG_NED_GAUSS = (0.17, 0.01, 0.48)
STANDARD_GRAVITY = 9.80665
#: IMU temperature reported (°C), a warm flight controller.
IMU_TEMPERATURE_C = 45.0


def _imu(ctx: Context) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    veh = ctx.vehicle
    r = veh.readings()
    if r is None:  # before the first control tick: the truth
        s = veh.truth
        return veh.specific_force_frd(), s.omega_frd_radps, ned_to_body(s.q_wxyz, MAG_NED_GAUSS)
    return r.imu.accel_frd_mps2, r.imu.gyro_frd_radps, r.mag_frd_gauss


def _baro(ctx: Context) -> tuple[float, float, float] | None:
    """(pressure hPa, temperature °C, altitude m AMSL) of the barometer, or None when it is off."""
    veh = ctx.vehicle
    b = veh.baro()
    if b is None:
        if veh.readings() is not None:
            return None
        alt = veh.local.home.alt_m - veh.truth.pos_ned_m[2]
        return atmosphere.pressure_pa(alt) / 100.0, atmosphere.temperature_k(alt) - 273.15, alt
    return b.pressure_pa / 100.0, b.temperature_k - 273.15, b.altitude_m


def highres_imu(ctx: Context) -> Any:
    f, w, mag = _imu(ctx)
    baro = _baro(ctx)
    p_hpa, t_c, alt = baro if baro is not None else (0.0, IMU_TEMPERATURE_C, 0.0)
    fields = 0x1FFF if baro is not None else 0x1FFF & ~(0x200 | 0x800)  # pressure, altitude invalid
    return M.MAVLink_highres_imu_message(ctx.sim_us, *f, *w, *mag, p_hpa, 0.0, alt, t_c, fields, 0)


def _milli(values: tuple[float, ...], scale: float) -> list[int]:
    return [i16(v * scale) for v in values]


def raw_imu(ctx: Context) -> Any:
    f, w, mag = _imu(ctx)
    return M.MAVLink_raw_imu_message(ctx.sim_us, *_milli(f, 1000.0 / STANDARD_GRAVITY), *_milli(w, 1000.0),
                                     *_milli(mag, 1000.0), 0, i16(IMU_TEMPERATURE_C * 100))


def scaled_imu2(ctx: Context) -> Any:
    f, w, mag = _imu(ctx)
    return M.MAVLink_scaled_imu2_message(ctx.time_boot_ms, *_milli(f, 1000.0 / STANDARD_GRAVITY),
                                         *_milli(w, 1000.0), *_milli(mag, 1000.0), i16(IMU_TEMPERATURE_C * 100))


def scaled_pressure(ctx: Context) -> list[Any]:
    """Absolute pressure (hPa) and temperature (cdegC) the barometer reads (none while it is off)."""
    baro = _baro(ctx)
    if baro is None:
        return []
    return [M.MAVLink_scaled_pressure_message(ctx.time_boot_ms, baro[0], 0.0, i16(baro[1] * 100), 0)]


def gps_raw(ctx: Context) -> Any:
    """The GPS's latest solution; ``eph``/``epv`` (cm ×100 of HDOP/VDOP) and accuracies from its noise."""
    veh = ctx.vehicle
    gps = veh.gps()
    if gps is None:
        s = veh.truth
        pos, vel, fix, sats = s.pos_ned_m, s.vel_ned_mps, M.GPS_FIX_TYPE_3D_FIX, 10
    else:
        pos, vel, fix, sats = gps.pos_ned_m, gps.vel_ned_mps, gps.fix_type, gps.satellites
    g = veh.local.ned_to_geodetic(pos)
    gs = math.hypot(vel[0], vel[1])
    cog = heading_cdeg(math.atan2(vel[1], vel[0])) if gs > 0.1 else 0
    locked = fix >= M.GPS_FIX_TYPE_3D_FIX
    return M.MAVLink_gps_raw_int_message(ctx.sim_us, fix, deg_e7(g.lat_deg), deg_e7(g.lon_deg),
                                         i32(g.alt_m * 1000), 80 if locked else 9999, 120 if locked else 9999,
                                         u16(gs * 100), cog, sats, i32(g.alt_m * 1000),
                                         300, 500, 100, 0, 0)


def vibration(ctx: Context) -> Any:
    """Accelerometer vibration (m/s² RMS) and clipping counts: none in this rigid simulation."""
    return M.MAVLink_vibration_message(ctx.sim_us, 0.0, 0.0, 0.0, 0, 0, 0)


def wind(ctx: Context) -> Any:
    """The wind where the vehicle is: the direction it comes from (deg), speed, vertical speed (m/s)."""
    direction, speed, up = ctx.vehicle.wind()
    return M.MAVLink_wind_message(direction, speed, up)
