/* The quiet loop's constant blocks, declared once by name.  C reads blk[PREFIX_name]; Python packs
 * its values by these names (sitl/runtime/quiet_layouts.py), and quiet.py refuses a build whose
 * names differ (the module's LAYOUTS), so a field out of place cannot go unseen.  Units in the names. */
#ifndef QUIET_LAYOUTS_H
#define QUIET_LAYOUTS_H

#define QUIET_SENSORS(X) \
    X(accel_sd_mps2) X(gyro_sd_radps) X(noise_throttle) X(accel_bias_x) X(accel_bias_y) X(accel_bias_z) \
    X(gyro_bias_x) X(gyro_bias_y) X(gyro_bias_z) X(compass_sd_gauss) X(baro_on) X(baro_sd_m) X(baro_glitch_m) \
    X(home_alt_m) X(field_n_gauss) X(field_e_gauss) X(field_d_gauss)
#define QUIET_LAND(X) X(weight_n) X(alt_m) X(speed_mps) X(time_s) X(thrust_fraction)
#define QUIET_LAUNCH(X) \
    X(recovering) X(point_n) X(point_e) X(point_d) X(tilt0_deg) X(radius_m) X(alt_m) X(speed_mps) X(tilt_deg) \
    X(hold_s)
#define QUIET_GUIDED(X) \
    X(on_path) X(hold_n) X(hold_e) X(hold_d) X(heading_rad) X(start_n) X(start_e) X(start_d) X(dir_n) X(dir_e) \
    X(dir_d) X(length_m) X(v_max_mps) X(a_max_mps2) X(end_n) X(end_e) X(end_d) X(leash_m) X(end_tol_m)
/* the estimator: on (0/1), its state x (attitude, position, velocity, gyro bias, vertical accel bias),
   the GPS-derived acceleration, its constants, the baro reference (NaN: none yet), the history's shift */
#define QUIET_ESTIMATOR(X) \
    X(on) X(q_w) X(q_x) X(q_y) X(q_z) X(pos_n) X(pos_e) X(pos_d) X(vel_n) X(vel_e) X(vel_d) X(gyro_bias_x) \
    X(gyro_bias_y) X(gyro_bias_z) X(accel_bias_d) X(gps_accel_n) X(gps_accel_e) X(gps_accel_d) X(g_mps2) \
    X(kp_tilt) X(kp_yaw) X(ki_bias) X(tilt_trust) X(field_heading_rad) X(baro_ref_m) X(baro_k1) X(baro_k2) \
    X(baro_k3) X(shift_0) X(shift_1) X(shift_2) X(shift_3)
/* the battery: its state, the motor constant k_m, the pack, the tick's period, the cell curve (12 + 12) */
#define QUIET_BATTERY(X) \
    X(consumed_mah) X(voltage_v) X(current_a) X(k_m) X(capacity_mah) X(cells) X(efficiency) X(avionics_a) \
    X(resistance_ohm) X(voltage_scale) X(period_us) \
    X(soc_0) X(soc_1) X(soc_2) X(soc_3) X(soc_4) X(soc_5) X(soc_6) X(soc_7) X(soc_8) X(soc_9) X(soc_10) \
    X(soc_11) X(cell_v_0) X(cell_v_1) X(cell_v_2) X(cell_v_3) X(cell_v_4) X(cell_v_5) X(cell_v_6) X(cell_v_7) \
    X(cell_v_8) X(cell_v_9) X(cell_v_10) X(cell_v_11)
#define QUIET_MONITOR(X) \
    X(mode) X(t0_us) X(pitch0_rad) X(point_n) X(point_e) X(tilt0_deg) X(launch_alt_m) X(radius_m) X(alt_m) \
    X(speed_mps) X(tilt_deg) X(hold_s) X(limit_s) X(point_d) X(period_us)

enum quiet_sensors {
#define X(name) SE_##name,
    QUIET_SENSORS(X)
#undef X
    N_SENSORS
};
enum quiet_land {
#define X(name) LD_##name,
    QUIET_LAND(X)
#undef X
    N_LAND
};
enum quiet_launch {
#define X(name) LA_##name,
    QUIET_LAUNCH(X)
#undef X
    N_LAUNCH
};
enum quiet_guided {
#define X(name) GD_##name,
    QUIET_GUIDED(X)
#undef X
    N_GUIDED
};
enum quiet_estimator {
#define X(name) ES_##name,
    QUIET_ESTIMATOR(X)
#undef X
    N_EST
};
enum quiet_battery {
#define X(name) BA_##name,
    QUIET_BATTERY(X)
#undef X
    N_BATTERY
};
enum quiet_monitor {
#define X(name) MO_##name,
    QUIET_MONITOR(X)
#undef X
    N_MONITOR
};

#endif
