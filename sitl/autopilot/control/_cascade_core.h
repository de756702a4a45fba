/*
 * The control cascade's tick in C without Python (a translation of sitl/autopilot/control/, the
 * reference; the layouts are those of sitl/autopilot/control/compiled_cascade.py).  Included by _cascade.c
 * and sitl/runtime/_quiet.c.
 */
#ifndef SITL_CASCADE_CORE_H
#define SITL_CASCADE_CORE_H

#include <math.h>

#define N_TARGET 16
#define N_STATE 13
#define N_PID 24
#define N_MODEL 31
#define H_POS 0
#define H_VEL 1
#define H_ANGLE 2
#define V_POS 0
#define V_OTHER 1
#define V_THRUST 2

/* The gains' layout, by name: the one list both sides follow.  C reads g[G_name]; Python packs
   its values by these names (compiled_cascade.GAIN_NAMES), so a field out of place cannot go unseen. */
#define CASCADE_GAINS(X) \
    X(pos_xy_p) X(pos_z_p) X(accel_xy_mps2) X(accel_z_mps2) X(speed_h_mps) X(speed_up_mps) \
    X(speed_dn_mps) X(angle_max_rad) X(ang_p_roll) X(ang_p_pitch) X(ang_p_yaw) \
    X(rate_max_roll_radps) X(rate_max_pitch_radps) X(rate_max_yaw_radps) X(rate_d_filter_hz) \
    X(vel_d_filter_hz) X(min_tilt_cos) X(min_up_force_g) X(mix_yaw_bisections) X(vel_n_kp) X(vel_n_ki) X(vel_n_kd) \
    X(vel_n_i_max) X(vel_e_kp) X(vel_e_ki) X(vel_e_kd) X(vel_e_i_max) X(vel_d_kp) X(vel_d_ki) \
    X(vel_d_kd) X(vel_d_i_max) X(rate_roll_kp) X(rate_roll_ki) X(rate_roll_kd) X(rate_roll_i_max) \
    X(rate_pitch_kp) X(rate_pitch_ki) X(rate_pitch_kd) X(rate_pitch_i_max) X(rate_yaw_kp) \
    X(rate_yaw_ki) X(rate_yaw_kd) X(rate_yaw_i_max)
enum cascade_gain {
#define X(name) G_##name,
    CASCADE_GAINS(X)
#undef X
    N_GAINS
};

static double dmin(double a, double b) { return a < b ? a : b; }
static double dmax(double a, double b) { return a > b ? a : b; }

/* pid.py: sqrt_controller */
static double sqrt_controller(double error, double p, double accel_max)
{
    if (accel_max <= 0.0 || p <= 0.0)
        return error * p;
    double linear = accel_max / (p * p);
    if (error > linear)
        return sqrt(2.0 * accel_max * (error - 0.5 * linear));
    if (error < -linear)
        return -sqrt(2.0 * accel_max * (-error - 0.5 * linear));
    return error * p;
}

/* pid.py: PID.update.  s = (integral, last_error, has_last, d_state); g = (kp, ki, kd, i_max). */
static double pid_update(double *s, const double *g, double d_alpha_hz, double error, double dt, int freeze)
{
    double kp = g[0], ki = g[1], kd = g[2], i_max = g[3];
    if (!freeze && ki != 0.0)
        s[0] = dmin(i_max, dmax(-i_max, s[0] + ki * error * dt));
    double d = 0.0;
    if (kd != 0.0 && s[2] != 0.0 && dt > 0.0) {
        double raw = (error - s[1]) / dt;
        double a = dt / (dt + 1.0 / (2.0 * M_PI * d_alpha_hz));
        s[3] += a * (raw - s[3]);
        d = s[3];
    }
    s[1] = error;
    s[2] = 1.0;
    return kp * error + s[0] + kd * d;
}

/* position.py: PositionController.velocity_target then update; returns the acceleration (the velocity
   PIDs' D filter is g[G_vel_d_filter_hz]). */
static void position_update(const double *t, const double *x, const double *g, double *pid,
                            double dt, int freeze_xy, int freeze_z, double *accel)
{
    double pos_xy_p = g[G_pos_xy_p], pos_z_p = g[G_pos_z_p];
    double accel_xy = g[G_accel_xy_mps2], accel_z = g[G_accel_z_mps2];
    double vh = isnan(t[13]) ? g[G_speed_h_mps] : t[13];
    int h = (int)t[0], v = (int)t[1];
    double vn, ve;
    if (h == H_POS) {
        double en = t[2] - x[0], ee = t[3] - x[1];
        double dist = sqrt(en * en + ee * ee);  /* not hypot: libm's and Python's differ in the last bit */
        double s = sqrt_controller(dist, pos_xy_p, accel_xy);
        vn = t[5] + (dist > 1e-9 ? s * en / dist : 0.0);
        ve = t[6] + (dist > 1e-9 ? s * ee / dist : 0.0);
    } else {
        vn = t[5];
        ve = t[6];
    }
    double sp = sqrt(vn * vn + ve * ve);
    if (sp > vh && vh > 0.0) {
        vn = vn * vh / sp;
        ve = ve * vh / sp;
    }
    double up = isnan(t[14]) ? g[G_speed_up_mps] : t[14];
    double dn = isnan(t[15]) ? g[G_speed_dn_mps] : t[15];
    double vd;
    if (v == V_POS)
        vd = t[7] + sqrt_controller(t[4] - x[2], pos_z_p, accel_z * 2.0);
    else
        vd = t[7];
    vd = dmax(-up, dmin(dn, vd));
    accel[0] = pid_update(pid + 0, g + G_vel_n_kp, g[G_vel_d_filter_hz], vn - x[3], dt, freeze_xy);
    accel[1] = pid_update(pid + 4, g + G_vel_e_kp, g[G_vel_d_filter_hz], ve - x[4], dt, freeze_xy);
    accel[2] = pid_update(pid + 8, g + G_vel_d_kp, g[G_vel_d_filter_hz], vd - x[5], dt, freeze_z);
}

/* attitude.py: _quat_from_axes */
static void quat_from_axes(const double *xb, const double *yb, const double *zb, double *q)
{
    double m00 = xb[0], m01 = yb[0], m02 = zb[0];
    double m10 = xb[1], m11 = yb[1], m12 = zb[1];
    double m20 = xb[2], m21 = yb[2], m22 = zb[2];
    double tr = m00 + m11 + m22, s;
    if (tr > 0.0) {
        s = 2.0 * sqrt(tr + 1.0);
        q[0] = 0.25 * s; q[1] = (m21 - m12) / s; q[2] = (m02 - m20) / s; q[3] = (m10 - m01) / s;
    } else if (m00 > m11 && m00 > m22) {
        s = 2.0 * sqrt(1.0 + m00 - m11 - m22);
        q[0] = (m21 - m12) / s; q[1] = 0.25 * s; q[2] = (m01 + m10) / s; q[3] = (m02 + m20) / s;
    } else if (m11 > m22) {
        s = 2.0 * sqrt(1.0 + m11 - m00 - m22);
        q[0] = (m02 - m20) / s; q[1] = (m01 + m10) / s; q[2] = 0.25 * s; q[3] = (m12 + m21) / s;
    } else {
        s = 2.0 * sqrt(1.0 + m22 - m00 - m11);
        q[0] = (m10 - m01) / s; q[1] = (m02 + m20) / s; q[2] = (m12 + m21) / s; q[3] = 0.25 * s;
    }
}

/* attitude.py: attitude_from_accel; writes q_des and the specific force f. */
static void attitude_from_accel(const double *a, double yaw, double g, double angle_max, double min_up_g,
                                double *q, double *f)
{
    double fx = a[0], fy = a[1], fz = a[2] - g;
    fz = dmin(fz, -min_up_g * g);  /* attitude.py's MIN_UP_FORCE_G, passed in the gains (G_min_up_force_g) */
    double h = sqrt(fx * fx + fy * fy);
    double h_max = -fz * tan(angle_max);
    if (h > h_max) {
        fx = fx * h_max / h;
        fy = fy * h_max / h;
    }
    double n = sqrt(fx * fx + fy * fy + fz * fz);
    double zb[3] = {-fx / n, -fy / n, -fz / n};
    double xc[3] = {cos(yaw), sin(yaw), 0.0};
    double yb[3] = {zb[1] * xc[2] - zb[2] * xc[1], zb[2] * xc[0] - zb[0] * xc[2], zb[0] * xc[1] - zb[1] * xc[0]};
    double ny = sqrt(yb[0] * yb[0] + yb[1] * yb[1] + yb[2] * yb[2]);
    yb[0] /= ny; yb[1] /= ny; yb[2] /= ny;
    double xb[3] = {yb[1] * zb[2] - yb[2] * zb[1], yb[2] * zb[0] - yb[0] * zb[2], yb[0] * zb[1] - yb[1] * zb[0]};
    quat_from_axes(xb, yb, zb, q);
    f[0] = fx; f[1] = fy; f[2] = fz;
}

/* attitude.py: mix.  m: model (rotor max thrust at 11, alloc_inv at 12..27 as rows of 4). */
static int mix(double collective, const double *tau, const double *m, double spin_min, int bisections, double *out)
{
    double t_max = m[11];
    double t_min = t_max * spin_min * spin_min;
    const double *inv = m + 12;
    double t[4];
    for (int i = 0; i < 4; i++)
        t[i] = inv[4 * i] * collective + inv[4 * i + 1] * tau[0] + inv[4 * i + 2] * tau[1] + inv[4 * i + 3] * tau[2];
    int ok = 1;
    for (int i = 0; i < 4; i++)
        if (!(t_min <= t[i] && t[i] <= t_max))
            ok = 0;
    if (ok) {
        double k = 1.0 / t_max;
        for (int i = 0; i < 4; i++)
            out[i] = sqrt(t[i] * k);
        return 0;
    }
    double base[4], d[4];
    for (int i = 0; i < 4; i++) {
        base[i] = inv[4 * i] * collective;
        d[i] = inv[4 * i + 1] * tau[0] + inv[4 * i + 2] * tau[1] + inv[4 * i + 3] * tau[2];
    }
    double span = t_max - t_min;
    int saturated = 0;
    double dmx = fmax(fmax(d[0], d[1]), fmax(d[2], d[3])), dmn = fmin(fmin(d[0], d[1]), fmin(d[2], d[3]));
    if (dmx - dmn > span) {
        saturated = 1;
        double rp[4];
        for (int i = 0; i < 4; i++)
            rp[i] = inv[4 * i + 1] * tau[0] + inv[4 * i + 2] * tau[1] + inv[4 * i + 3] * 0.0;
        double rmx = fmax(fmax(rp[0], rp[1]), fmax(rp[2], rp[3])), rmn = fmin(fmin(rp[0], rp[1]), fmin(rp[2], rp[3]));
        if (rmx - rmn > span) {
            double k = span / (rmx - rmn);
            for (int i = 0; i < 4; i++)
                d[i] = k * rp[i];
        } else {
            double lo = 0.0, hi = 1.0;
            for (int it = 0; it < bisections; it++) {
                double mid = 0.5 * (lo + hi), tr[4];
                for (int i = 0; i < 4; i++)
                    tr[i] = inv[4 * i + 1] * tau[0] + inv[4 * i + 2] * tau[1] + inv[4 * i + 3] * (mid * tau[2]);
                double tmx = fmax(fmax(tr[0], tr[1]), fmax(tr[2], tr[3]));
                double tmn = fmin(fmin(tr[0], tr[1]), fmin(tr[2], tr[3]));
                if (tmx - tmn <= span)
                    lo = mid;
                else
                    hi = mid;
            }
            for (int i = 0; i < 4; i++)
                d[i] = inv[4 * i + 1] * tau[0] + inv[4 * i + 2] * tau[1] + inv[4 * i + 3] * (lo * tau[2]);
        }
    }
    double th[4];
    for (int i = 0; i < 4; i++)
        th[i] = base[i] + d[i];
    double thx = fmax(fmax(th[0], th[1]), fmax(th[2], th[3])), thn = fmin(fmin(th[0], th[1]), fmin(th[2], th[3]));
    double shift = 0.0;
    if (thx > t_max)
        shift = t_max - thx;
    if (thn + shift < t_min)
        shift = t_min - thn;
    if (shift != 0.0)
        saturated = 1;
    for (int i = 0; i < 4; i++)
        out[i] = sqrt(dmax(th[i] + shift, 0.0) / t_max);
    return saturated;
}

/* One tick: throttles into thr (4), the collective (N) and the desired attitude q_des (4); pid (24)
   is updated in place.  Returns 1 when the mix saturated. */
static int cascade_step(const double *t, const double *x, const double *g, double *pid, const double *m, double dt,
                        int frozen, double spin_min, double *thr, double *collective_out, double *q_des)
{
    double mass = m[0], grav = m[1], angle_max = g[G_angle_max_rad], d_alpha = g[G_rate_d_filter_hz];
    double collective;
    if ((int)t[0] == H_ANGLE) {
        double roll = t[8], pitch = t[9], yaw = t[11];
        double cr = cos(0.5 * roll), sr = sin(0.5 * roll), cp = cos(0.5 * pitch), spp = sin(0.5 * pitch);
        double cy = cos(0.5 * yaw), sy = sin(0.5 * yaw);
        q_des[0] = cr * cp * cy + sr * spp * sy;
        q_des[1] = sr * cp * cy - cr * spp * sy;
        q_des[2] = cr * spp * cy + sr * cp * sy;
        q_des[3] = cr * cp * sy - sr * spp * cy;
        double tilt_cos = dmax(cos(roll) * cos(pitch), g[G_min_tilt_cos]);  /* cascade.py's MIN_TILT_COS */
        if ((int)t[1] == V_THRUST) {
            collective = t[10] * (mass * grav) / tilt_cos;
        } else {
            double acc[3];
            position_update(t, x, g, pid, dt, 1, frozen, acc);
            collective = mass * (grav - acc[2]) / tilt_cos;
        }
    } else {
        double acc[3], f[3];
        position_update(t, x, g, pid, dt, frozen, frozen, acc);
        attitude_from_accel(acc, t[11], grav, angle_max, g[G_min_up_force_g], q_des, f);
        double w = x[6], qx = x[7], qy = x[8], qz = x[9];
        double zb0 = 2 * (qx * qz + w * qy), zb1 = 2 * (qy * qz - w * qx), zb2 = 1 - 2 * (qx * qx + qy * qy);
        collective = dmax(0.0, -mass * (f[0] * zb0 + f[1] * zb1 + f[2] * zb2));
    }
    /* attitude.py: rate_target, e = conj(q) * q_des */
    double aw = x[6], ax = -x[7], ay = -x[8], az = -x[9];
    double bw = q_des[0], bx = q_des[1], by = q_des[2], bz = q_des[3];
    double e[4] = {aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                   aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw};
    if (e[0] < 0.0) {
        e[0] = -e[0]; e[1] = -e[1]; e[2] = -e[2]; e[3] = -e[3];
    }
    double vn = sqrt(e[1] * e[1] + e[2] * e[2] + e[3] * e[3]);
    double k = vn > 1e-12 ? 2.0 * atan2(vn, e[0]) / vn : 2.0;
    double rates[3];
    for (int i = 0; i < 3; i++) {
        double r = g[G_ang_p_roll + i] * k * e[i + 1] + (i == 2 ? t[12] : 0.0);
        rates[i] = dmax(-g[G_rate_max_roll_radps + i], dmin(g[G_rate_max_roll_radps + i], r));
    }
    /* attitude.py: torque = I alpha + w x I w */
    double alpha[3];
    for (int i = 0; i < 3; i++)
        alpha[i] = pid_update(pid + 12 + 4 * i, g + G_rate_roll_kp + 4 * i, d_alpha, rates[i] - x[10 + i], dt, frozen) * m[28 + i];
    const double *I = m + 2;
    double p = x[10], q = x[11], r = x[12];
    double hx = I[0] * p + I[1] * q + I[2] * r, hy = I[3] * p + I[4] * q + I[5] * r;
    double hz = I[6] * p + I[7] * q + I[8] * r;
    double tau[3] = {I[0] * alpha[0] + I[1] * alpha[1] + I[2] * alpha[2] + (q * hz - r * hy),
                     I[3] * alpha[0] + I[4] * alpha[1] + I[5] * alpha[2] + (r * hx - p * hz),
                     I[6] * alpha[0] + I[7] * alpha[1] + I[8] * alpha[2] + (p * hy - q * hx)};
    *collective_out = collective;
    return mix(collective, tau, m, spin_min, (int)g[G_mix_yaw_bisections], thr);
}

#endif
