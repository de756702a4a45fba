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
enum quiet_monitor {
#define X(name) MO_##name,
    QUIET_MONITOR(X)
#undef X
    N_MONITOR
};

#endif
