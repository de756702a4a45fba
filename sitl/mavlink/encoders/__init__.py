"""One encoder per telemetry message: a function from a service Context to the message(s).

Grouped by what they report: :mod:`.state` (attitude, position, navigation),
:mod:`.sensors` (IMU, barometer, GPS), :mod:`.status` (health, power, outputs,
channels, estimator, fence), :mod:`.system` (home, time, identity, modes,
energy).  :data:`ENCODERS` maps each message id to its encoder; an encoder
returns one message, or a list (several, or none when there is nothing to say).
"""

from __future__ import annotations

from typing import Any, Callable

from sitl.mavlink.dialect import MAV as M
from sitl.mavlink.encoders import sensor_messages as sensors, state, status, system
from sitl.mavlink.services.service import Context
from sitl.mavlink.services.mission import mission_current_message

ENERGY_ID = system.ENERGY_ID

ENCODERS: dict[int, Callable[[Context], Any]] = {
    M.MAVLINK_MSG_ID_SYS_STATUS: status.sys_status,
    M.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: status.extended_sys_state,
    M.MAVLINK_MSG_ID_BATTERY_STATUS: status.battery_status,
    M.MAVLINK_MSG_ID_POWER_STATUS: status.power_status,
    M.MAVLINK_MSG_ID_MEMINFO: status.meminfo,
    M.MAVLINK_MSG_ID_SERVO_OUTPUT_RAW: status.servo_output_raw,
    M.MAVLINK_MSG_ID_RC_CHANNELS: status.rc_channels,
    M.MAVLINK_MSG_ID_EKF_STATUS_REPORT: status.ekf_status_report,
    M.MAVLINK_MSG_ID_FENCE_STATUS: status.fence_status,
    M.MAVLINK_MSG_ID_AHRS: status.ahrs,
    M.MAVLINK_MSG_ID_ATTITUDE: state.attitude,
    M.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: state.attitude_quaternion,
    M.MAVLINK_MSG_ID_LOCAL_POSITION_NED: state.local_position,
    M.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: state.global_position,
    M.MAVLINK_MSG_ID_VFR_HUD: state.vfr_hud,
    M.MAVLINK_MSG_ID_AHRS2: state.ahrs2,
    M.MAVLINK_MSG_ID_SIMSTATE: state.simstate,
    M.MAVLINK_MSG_ID_SIM_STATE: state.sim_state,
    M.MAVLINK_MSG_ID_WIND: sensors.wind,
    M.MAVLINK_MSG_ID_NAV_CONTROLLER_OUTPUT: state.nav_controller_output,
    M.MAVLINK_MSG_ID_POSITION_TARGET_GLOBAL_INT: state.position_target_global_int,
    M.MAVLINK_MSG_ID_HIGHRES_IMU: sensors.highres_imu,
    M.MAVLINK_MSG_ID_RAW_IMU: sensors.raw_imu,
    M.MAVLINK_MSG_ID_SCALED_IMU2: sensors.scaled_imu2,
    M.MAVLINK_MSG_ID_SCALED_PRESSURE: sensors.scaled_pressure,
    M.MAVLINK_MSG_ID_GPS_RAW_INT: sensors.gps_raw,
    M.MAVLINK_MSG_ID_VIBRATION: sensors.vibration,
    M.MAVLINK_MSG_ID_HOME_POSITION: system.home_position,
    M.MAVLINK_MSG_ID_SYSTEM_TIME: system.system_time,
    M.MAVLINK_MSG_ID_AUTOPILOT_VERSION: system.autopilot_version,
    M.MAVLINK_MSG_ID_MISSION_CURRENT: mission_current_message,
    ENERGY_ID: system.energy,
}

__all__ = ["ENCODERS", "ENERGY_ID", "state", "sensors", "status", "system"]
