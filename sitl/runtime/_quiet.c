/*
 * Quiet flight in one call: Simulation.step()'s loop for a vehicle holding a point or flying a
 * line in GUIDED, with its 400 Hz ticks (sensors, estimator, land detector, launch recovery,
 * GUIDED's target, the cascade), the physics steps between them and the launch monitor, without
 * the interpreter between them.  sitl/runtime/quiet.py decides when a vehicle is quiet, packs
 * the arguments and unpacks the result; the Python path is the reference, and
 * tests/unit/test_quiet.py checks that this gives the same floats, bit for bit.
 *
 * The loop stops, with everything written back as of that moment, wherever Python must look:
 * a tick at or after stop_tick_us (the GPS, the 10 Hz checks), a tick that would see a
 * touchdown or a recovery, the sensors' drawn normals running out, a physics segment reaching
 * the ground or a non-finite state (not taken: Python redoes it), a launch monitor look that
 * would end the vehicle's part of the report (taken up to the look, which Python makes), a gust,
 * the rocket's impact, or max_steps.  The battery's 100 Hz tick runs here too; the wind (100 Hz,
 * its turbulence drawn from the simulation's generator) and the rocket (100 Hz) are stepped by
 * calling back into Python (hooks), in the same order as the Python loop.
 *
 * Built as an optional extension (pyproject.toml): without it every tick runs in Python.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#include "_read_floats.h"
#include "autopilot/_estimator_core.h"
#include "autopilot/control/_cascade_core.h"
#include "physics/_kernel_core.h"
#include "runtime/_quiet_layouts.h"

#define N_SOC 12
_Static_assert(BA_cell_v_0 - BA_soc_0 == N_SOC && N_BATTERY - BA_cell_v_0 == N_SOC, "the cell curve's 12 + 12 points");
_Static_assert(ES_accel_bias_d - ES_q_w == 13, "the estimator's x is 14 wide");
#define RAD_TO_DEG (180.0 / M_PI)

/* Why the loop stopped (the first element of the result). */
enum { STOP_STEPS = 0, STOP_TICK = 1, STOP_AUTOPILOT = 2, STOP_NOISE = 3, STOP_PHYSICS = 4, STOP_MONITOR = 5,
       STOP_WIND = 6, STOP_ROCKET = 7 };

typedef struct {
    /* the simulation */
    long long t_us, next_control_us, held_us, next_battery_us, monitor_due_us, ap_now_us, rocket_due_us;
    double x[13], w[4], throttle[4], wind[3];
    long noise_i;
    /* the autopilot */
    double est[14], omega[3], accel_ned[3], baro_innov;
    double land_since;       /* -1: None */
    double inside_since;     /* -1: None */
    double path_s, path_speed;
    double pid[N_PID], collective, desired_q[4];
    int saturated;
    /* the launch monitor: max pitch excursion, tilt, drift, altitude loss, gain; hold start (-1: None) */
    double mon[6];
    /* the battery: consumed mAh, voltage, current, now and as the last tick was given it */
    double bat[3], bat_at_tick[3];
    long long last_battery_us;
    /* the last tick's readings and target (for the Python objects) */
    long long tick_t_us;
    double truth_x[13], truth_w[4], imu[6], mag[3], baro[2], target[6];
} Quiet;

static double pymin(double a, double b) { return b < a ? b : a; }  /* Python's min(a, b) */
static double pymax(double a, double b) { return b > a ? b : a; }  /* Python's max(a, b) */

static double tilt_deg(const double *q)
{
    double c = 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]);
    return acos(pymax(-1.0, pymin(1.0, c))) * RAD_TO_DEG;
}

/* sitl/autopilot/launch_sequence.py: within_recovery (rc: radius, altitude, speed, tilt). */
static int within_recovery(const double *pos, const double *vel, const double *q, const double *point,
                           double tilt0, const double *rc)
{
    double a = pos[0] - point[0], b = pos[1] - point[1];
    double dh = sqrt(a * a + b * b);
    double dv = fabs(pos[2] - point[2]);
    double speed = sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
    return dh <= rc[0] && dv <= rc[1] && speed <= rc[2] && tilt_deg(q) <= rc[3] + pymax(tilt0, 0.0);
}

/* Python's -(-a // b), b > 0: a / b rounded up. */
static long long ceil_div(long long a, long long b) { return a >= 0 ? (a + b - 1) / b : -((-a) / b); }

static long long steps_to(long long end, long long t, long long dt)
{
    /* Python's max(1, -(-(end - t) // dt)) */
    long long k = ceil_div(end - t, dt);
    return k < 1 ? 1 : k;
}

static double next_normal(PyObject *buf, long *i)
{
    return PyFloat_AS_DOUBLE(PyList_GET_ITEM(buf, (*i)++));
}

/* The arguments that stay the same through a batch. */
typedef struct {
    long long period_us, dt_us, max_steps, stop_tick_us;
    double c[N_CONSTANTS], max_speed, batc[N_BATTERY], sens[N_SENSORS], estc[N_EST], land[N_LAND], launch[N_LAUNCH],
        guided[N_GUIDED], gains[N_GAINS], model[N_MODEL], spin_min, monc[N_MONITOR];
    PyObject *noise, *wind_hook, *rocket_hook;
} Fixed;

/* One control tick into q (a copy); 0 when Python must make it (q is then not to be kept). */
static int tick(Quiet *q, const Fixed *f, int *why)
{
    const double *s = f->sens, *ec = f->estc, *la = f->launch, *gd = f->guided;
    long long t = q->t_us;
    if (t >= f->stop_tick_us) {
        *why = STOP_TICK;
        return 0;
    }
    /* sensors: sitl/runtime/sensor_suite.py SensorSuite.sample */
    double e9[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, q->wind[0], q->wind[1], q->wind[2]}, fw[9];
    wrench(q->w[0], q->w[1], q->w[2], q->w[3], f->c, e9, fw);
    if (f->c[35] != 0.0)
        drag(q->x, fw, e9, f->c, fw);
    double sf[3] = {fw[0] * f->c[0], fw[1] * f->c[0], fw[2] * f->c[0]};
    const double *th = q->throttle;
    int noisy = (s[SE_accel_sd_mps2] > 0.0 || s[SE_gyro_sd_radps] > 0.0) && (th[0] + th[1] + th[2] + th[3]) * 0.25 > s[SE_noise_throttle];
    int need = (noisy ? 6 : 0) + (s[SE_compass_sd_gauss] > 0.0 ? 3 : 0) + (s[SE_baro_on] != 0.0 && s[SE_baro_sd_m] > 0.0 ? 1 : 0);
    if (q->noise_i + need > PyList_GET_SIZE(f->noise)) {
        *why = STOP_NOISE;
        return 0;
    }
    const double *om = q->x + 10;
    if (noisy) {
        double n[6];
        for (int i = 0; i < 6; i++) n[i] = next_normal(f->noise, &q->noise_i);
        for (int i = 0; i < 3; i++) q->imu[i] = sf[i] + s[SE_accel_bias_x + i] + s[SE_accel_sd_mps2] * n[i];
        for (int i = 0; i < 3; i++) q->imu[3 + i] = om[i] + s[SE_gyro_bias_x + i] + s[SE_gyro_sd_radps] * n[3 + i];
    } else {
        for (int i = 0; i < 3; i++) q->imu[i] = sf[i] + s[SE_accel_bias_x + i];
        for (int i = 0; i < 3; i++) q->imu[3 + i] = om[i] + s[SE_gyro_bias_x + i];
    }
    {
        double w = q->x[6], x = q->x[7], y = q->x[8], z = q->x[9], a = s[SE_field_n_gauss], b = s[SE_field_e_gauss], c = s[SE_field_d_gauss];
        q->mag[0] = (1 - 2 * (y * y + z * z)) * a + 2 * (x * y + w * z) * b + 2 * (x * z - w * y) * c;
        q->mag[1] = 2 * (x * y - w * z) * a + (1 - 2 * (x * x + z * z)) * b + 2 * (y * z + w * x) * c;
        q->mag[2] = 2 * (x * z + w * y) * a + 2 * (y * z - w * x) * b + (1 - 2 * (x * x + y * y)) * c;
        if (s[SE_compass_sd_gauss] > 0.0)
            for (int i = 0; i < 3; i++) q->mag[i] = q->mag[i] + s[SE_compass_sd_gauss] * next_normal(f->noise, &q->noise_i);
    }
    int baro_on = s[SE_baro_on] != 0.0;
    if (baro_on) {
        double alt = s[SE_home_alt_m] - q->x[2];
        double normal = s[SE_baro_sd_m] > 0.0 ? next_normal(f->noise, &q->noise_i) : 0.0;
        q->baro[0] = alt + s[SE_baro_glitch_m] + s[SE_baro_sd_m] * normal;
        q->baro[1] = alt;
    }
    memcpy(q->truth_x, q->x, sizeof q->x);
    memcpy(q->truth_w, q->w, sizeof q->w);

    /* the autopilot: sitl/autopilot/autopilot.py Autopilot.update */
    double dt = (double)(t - q->ap_now_us) * 1e-6;
    double pos[3], vel[3], att[4], rates[3];
    if (ec[ES_on] != 0.0) {
        /* estimator.py Estimator.update (no GPS solution in a batch) */
        const double *a = ec + ES_gps_accel_n;
        double imu9[9] = {q->imu[0], q->imu[1], q->imu[2], q->imu[3], q->imu[4], q->imu[5],
                          q->mag[0], q->mag[1], q->mag[2]};
        double k9[9] = {a[0], a[1], a[2] - ec[ES_g_mps2], ec[ES_g_mps2], ec[ES_kp_tilt], ec[ES_kp_yaw], ec[ES_ki_bias],
                        ec[ES_tilt_trust], ec[ES_field_heading_rad]};
        double out[20];
        estimator_predict(q->est, imu9, k9, dt, out);
        memcpy(q->est, out, 14 * sizeof(double));
        memcpy(q->omega, out + 14, 3 * sizeof(double));
        memcpy(q->accel_ned, out + 17, 3 * sizeof(double));
        if (baro_on) {
            double err = (ec[ES_baro_ref_m] - q->baro[0]) - q->est[6];
            q->baro_innov = err;
            q->est[6] += ec[ES_baro_k1] * err * dt;
            q->est[9] += ec[ES_baro_k2] * err * dt;
            q->est[13] -= ec[ES_baro_k3] * err * dt;
        }
        for (int i = 0; i < 3; i++) {
            pos[i] = q->est[4 + i];
            vel[i] = q->est[7 + i];
            rates[i] = q->omega[i];
        }
        for (int i = 0; i < 4; i++) att[i] = q->est[i];
    } else {
        for (int i = 0; i < 3; i++) {
            pos[i] = q->x[i];
            vel[i] = q->x[3 + i];
            rates[i] = q->x[10 + i];
        }
        for (int i = 0; i < 4; i++) att[i] = q->x[6 + i];
    }
    /* land_detector.py LandDetector.update, flying (resting is False in the air) */
    {
        const double *ld = f->land;
        double alt = -pos[2];
        double speed = sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
        int low_thrust = q->collective < ld[LD_thrust_fraction] * ld[LD_weight_n];
        if (alt < ld[LD_alt_m] && speed < ld[LD_speed_mps] && low_thrust) {
            if (q->land_since < 0.0)
                q->land_since = (double)t;
            if (((double)t - q->land_since) * 1e-6 >= ld[LD_time_s]) {
                *why = STOP_AUTOPILOT; /* a touchdown: the mode and the events are Python's */
                return 0;
            }
        } else {
            q->land_since = -1.0;
        }
    }
    /* launch.py LaunchSequencer.update, recovering */
    if (la[LA_recovering] != 0.0) {
        if (!within_recovery(pos, vel, att, la + LA_point_n, la[LA_tilt0_deg], la + LA_radius_m)) {
            q->inside_since = -1.0;
        } else {
            if (q->inside_since < 0.0)
                q->inside_since = (double)t;
            if (((double)t - q->inside_since) * 1e-6 >= la[LA_hold_s]) {
                *why = STOP_AUTOPILOT; /* recovered: the status text is Python's */
                return 0;
            }
        }
    }
    /* modes/guided.py Guided.update: hold, or nav.py PathFollower.update */
    double *tg = q->target;
    if (gd[GD_on_path] != 0.0) {
        const double *start = gd + GD_start_n, *dir = gd + GD_dir_n, *end = gd + GD_end_n;
        double length = gd[GD_length_m], v_max = gd[GD_v_max_mps], a_max = gd[GD_a_max_mps2];
        if (q->path_s >= length) {
            for (int i = 0; i < 3; i++) {
                tg[i] = end[i];
                tg[3 + i] = 0.0;
            }
        } else {
            double sm = q->path_s;
            double c0 = start[0] + dir[0] * sm, c1 = start[1] + dir[1] * sm, c2 = start[2] + dir[2] * sm;
            double d0 = c0 - pos[0], d1 = c1 - pos[1], d2 = c2 - pos[2];
            double lag = sqrt(d0 * d0 + d1 * d1 + d2 * d2);
            double remaining = length - sm;
            double target = pymin(v_max, sqrt(2.0 * a_max * remaining));
            if (lag > gd[GD_leash_m])
                target = 0.0;
            double step = a_max * dt;
            q->path_speed += pymax(-step, pymin(step, target - q->path_speed));
            q->path_s = pymin(length, q->path_s + q->path_speed * dt);
            if (length - q->path_s < gd[GD_end_tol_m]) {
                q->path_s = length;
                q->path_speed = 0.0;
            }
            double v = q->path_speed;
            sm = q->path_s;
            tg[0] = start[0] + dir[0] * sm;
            tg[1] = start[1] + dir[1] * sm;
            tg[2] = start[2] + dir[2] * sm;
            tg[3] = dir[0] * v;
            tg[4] = dir[1] * v;
            tg[5] = dir[2] * v;
        }
    } else {
        for (int i = 0; i < 3; i++) {
            tg[i] = gd[GD_hold_n + i];
            tg[3 + i] = 0.0;
        }
    }
    /* control/cascade.py ControlCascade.update (engine.py's layouts) */
    double t16[N_TARGET] = {0.0, 0.0, tg[0], tg[1], tg[2], tg[3], tg[4], tg[5], 0.0, 0.0, 1.0, gd[GD_heading_rad], 0.0,
                            NAN, NAN, NAN};
    double x13[N_STATE] = {pos[0], pos[1], pos[2], vel[0], vel[1], vel[2], att[0], att[1], att[2], att[3],
                           rates[0], rates[1], rates[2]};
    double thr[4];
    q->saturated = cascade_step(t16, x13, f->gains, q->pid, f->model, dt, q->saturated, f->spin_min, thr,
                                &q->collective, q->desired_q);
    memcpy(q->throttle, thr, sizeof thr);
    q->ap_now_us = t;
    q->tick_t_us = t;
    return 1;
}

/* physics/battery.py battery_update with rotor_shaft_power_w, as simulation.py _battery_tick calls them
   (b: 0..2 the state, 3 k_m, 4 capacity mAh, 5 cells, 6 efficiency, 7 avionics A, 8 R, 9 voltage scale,
   10 period µs, 11.. the cell curve's states of charge, then its voltages). */
static void battery_tick(Quiet *q, const double *b)
{
    double dt = (double)(q->t_us - q->last_battery_us) * 1e-6;
    double total = 0.0;
    for (int i = 0; i < 4; i++) total += pow(fabs(q->w[i]), 3.0);
    double shaft = b[BA_k_m] * total;
    double soc = pymax(0.0, 1.0 - q->bat[0] / b[BA_capacity_mah]);
    soc = pymin(pymax(soc, 0.0), 1.0);
    const double *socs = b + BA_soc_0, *cell_v = b + BA_cell_v_0;
    int i = 0;
    while (i < N_SOC && !(socs[i] > soc)) i++;  /* bisect_right */
    i -= 1;
    if (i < 0) i = 0;
    if (i > N_SOC - 2) i = N_SOC - 2;
    double f = (soc - socs[i]) / (socs[i + 1] - socs[i]);
    double v = b[BA_cells] * (cell_v[i] + f * (cell_v[i + 1] - cell_v[i]));
    double ocv = b[BA_voltage_scale] == 1.0 ? v : v * b[BA_voltage_scale];
    double power = pymax(shaft, 0.0) / b[BA_efficiency] + ocv * b[BA_avionics_a];
    double r = b[BA_resistance_ohm];
    double disc = ocv * ocv - 4.0 * r * power;
    double current = disc > 0.0 ? (ocv - sqrt(disc)) / (2.0 * r) : ocv / (2.0 * r);
    q->bat[0] = q->bat[0] + current * dt / 3.6;
    q->bat[1] = ocv - current * r;
    q->bat[2] = current;
    q->last_battery_us = q->t_us;
    q->next_battery_us = q->t_us + (long long)b[BA_period_us];
}

/* Rows of doubles for a sitl.core.history.History (handed over as one bytes). */
typedef struct {
    double *d;
    size_t n, cap;
} Rows;

static int rows_add(Rows *r, const double *v, size_t k)
{
    if (r->n + k > r->cap) {
        size_t cap = r->cap ? 2 * r->cap : 512;
        while (cap < r->n + k) cap *= 2;
        double *d = realloc(r->d, cap * sizeof(double));
        if (d == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        r->d = d;
        r->cap = cap;
    }
    memcpy(r->d + r->n, v, k * sizeof(double));
    r->n += k;
    return 0;
}

/* The rows of one tick: the sensors' delay line (t, position, velocity) and the estimator's past
   state (t, north, east, v north, v east, less the history's shift). */
static int add_history(Rows *sens, Rows *est, const Quiet *n, const double *est_shift, int estimating)
{
    double t = (double)n->t_us;
    const double *x = n->truth_x;
    double s[7] = {t, x[0], x[1], x[2], x[3], x[4], x[5]};
    if (rows_add(sens, s, 7))
        return -1;
    if (!estimating)
        return 0;
    const double *e = n->est, *sh = est_shift;
    double r[5] = {t, e[4] - sh[0], e[5] - sh[1], e[7] - sh[2], e[8] - sh[3]};
    return rows_add(est, r, 5);
}

/* The launch monitor's look after a physics segment (launch_report.py LaunchMonitor._track_vehicle);
   0 when the look would end the vehicle's part (Python makes it). */
static int monitor_look(Quiet *q, const Fixed *f)
{
    const double *mc = f->monc;
    double elapsed = (double)(q->t_us - (long long)mc[MO_t0_us]) * 1e-6;
    if (mc[MO_mode] == 1.0) {
        const double *x = q->x, *qq = q->x + 6;
        double sp = 2.0 * (qq[0] * qq[2] - qq[3] * qq[1]);
        double pitch = fabs(sp) >= 1.0 ? copysign(M_PI / 2.0, sp) : asin(sp);
        double m[6];
        memcpy(m, q->mon, sizeof m);
        m[0] = pymax(m[0], fabs(pitch - mc[MO_pitch0_rad]) * RAD_TO_DEG);
        m[1] = pymax(m[1], tilt_deg(qq));
        double dn = x[0] - mc[MO_point_n], de = x[1] - mc[MO_point_e];
        m[2] = pymax(m[2], sqrt(dn * dn + de * de));
        double alt_err = -x[2] - mc[MO_launch_alt_m];
        m[3] = pymax(m[3], -alt_err);
        m[4] = pymax(m[4], alt_err);
        double pos0[3] = {mc[MO_point_n], mc[MO_point_e], mc[MO_point_d]};
        if (!within_recovery(x, x + 3, qq, pos0, mc[MO_tilt0_deg], mc + MO_radius_m)) {
            m[5] = -1.0;
        } else if (m[5] < 0.0) {
            m[5] = (double)q->t_us;
        } else if (((double)q->t_us - m[5]) * 1e-6 >= mc[MO_hold_s]) {
            return 0;
        }
        if (elapsed > mc[MO_limit_s])
            return 0;
        memcpy(q->mon, m, sizeof m);
        return 1;
    }
    return elapsed > mc[MO_limit_s] ? 0 : 1;
}

/* The kernel's x (13) and the rotor speeds (4) as one 17-vector (the Python side's state layout). */
static void pack17(const double *x, const double *w, double *out)
{
    memcpy(out, x, 13 * sizeof(double));
    memcpy(out + 13, w, 4 * sizeof(double));
}

static PyObject *result(const Quiet *q, int why, long long steps, long long ticks)
{
    PyObject *out = PyTuple_New(18);
    if (out == NULL)
        return NULL;
#define FLOATS(dst, src, n)                                                  \
    do {                                                                     \
        PyObject *tp = PyTuple_New(n);                                       \
        if (tp == NULL) {                                                    \
            Py_DECREF(out);                                                  \
            return NULL;                                                     \
        }                                                                    \
        for (int i_ = 0; i_ < (n); i_++)                                     \
            PyTuple_SET_ITEM(tp, i_, PyFloat_FromDouble((src)[i_]));         \
        PyTuple_SET_ITEM(out, dst, tp);                                      \
    } while (0)
    PyTuple_SET_ITEM(out, 0, Py_BuildValue("(iLL)", why, steps, ticks));
    PyTuple_SET_ITEM(out, 1, Py_BuildValue("(LLLLLLLLlL)", q->t_us, q->next_control_us, q->held_us,
                                           q->next_battery_us, q->monitor_due_us, q->ap_now_us, q->rocket_due_us,
                                           q->tick_t_us, q->noise_i, q->last_battery_us));
    double x17[17], tx[17];
    pack17(q->x, q->w, x17);
    FLOATS(2, x17, 17);
    FLOATS(3, q->throttle, 4);
    FLOATS(4, q->wind, 3);
    FLOATS(5, q->est, 14);
    double extra[7] = {q->omega[0], q->omega[1], q->omega[2], q->accel_ned[0], q->accel_ned[1], q->accel_ned[2],
                       q->baro_innov};
    FLOATS(6, extra, 7);
    pack17(q->truth_x, q->truth_w, tx);
    FLOATS(7, tx, 17);
    FLOATS(8, q->imu, 6);
    FLOATS(9, q->mag, 3);
    FLOATS(10, q->baro, 2);
    FLOATS(11, q->target, 6);
    double ap[4] = {q->land_since, q->inside_since, q->path_s, q->path_speed};
    FLOATS(12, ap, 4);
    FLOATS(13, q->pid, N_PID);
    double cas[6] = {(double)q->saturated, q->collective, q->desired_q[0], q->desired_q[1], q->desired_q[2],
                     q->desired_q[3]};
    FLOATS(14, cas, 6);
    FLOATS(15, q->mon, 6);
    FLOATS(16, q->bat, 3);
    FLOATS(17, q->bat_at_tick, 3);
#undef FLOATS
    for (int i = 0; i < 18; i++)
        if (PyTuple_GET_ITEM(out, i) == NULL) {
            Py_DECREF(out);
            return NULL;
        }
    return out;
}

/* quiet_ticks(times, state, throttle, wind, constants, max_speed, battery, sensors, noise, estimator, carried,
 *             land, launch, guided, gains, pid, model, cascade, monitor, monitor_state, hooks)
 *   -> (18-tuple, the sensors' history rows, the estimator's history rows as bytes of doubles);
 *   sitl/runtime/quiet.py's docstring gives every layout. */
static PyObject *run(Quiet q, Fixed *f, Rows *sens, Rows *est);

static PyObject *quiet_ticks(PyObject *self, PyObject *args)
{
    PyObject *times, *state, *thro, *windo, *co, *bato, *senso, *noise, *esto, *carried, *lando, *launcho, *guidedo,
        *gainso, *pido, *modelo, *cascadeo, *monco, *mono, *hooks;
    double max_speed;
    if (!PyArg_ParseTuple(args, "O!" "OOOO" "d" "OO" "O!" "OOOOOOOOOOO" "O!", &PyTuple_Type, &times, &state, &thro,
                          &windo, &co, &max_speed, &bato, &senso, &PyList_Type, &noise, &esto, &carried, &lando,
                          &launcho, &guidedo, &gainso, &pido, &modelo, &cascadeo, &monco, &mono, &PyTuple_Type,
                          &hooks))
        return NULL;
    Quiet q;
    Fixed f;
    memset(&q, 0, sizeof q);
    long noise_i;
    if (!PyArg_ParseTuple(times, "LLLLLLLLLLLl", &q.t_us, &q.next_control_us, &f.period_us, &f.dt_us, &f.max_steps,
                          &f.stop_tick_us, &q.held_us, &q.next_battery_us, &q.monitor_due_us, &q.ap_now_us,
                          &q.rocket_due_us, &noise_i))
        return NULL;
    q.noise_i = noise_i;
    double x17[17], carry[12], cas[3];
    if (read_floats(state, x17, 17, "state") || read_floats(thro, q.throttle, 4, "throttle")
        || read_floats(windo, q.wind, 3, "wind") || read_floats(co, f.c, N_CONSTANTS, "constants")
        || read_floats(bato, f.batc, N_BATTERY, "battery")
        || read_floats(senso, f.sens, N_SENSORS, "sensors") || read_floats(esto, f.estc, N_EST, "estimator")
        || read_floats(carried, carry, 12, "carried") || read_floats(lando, f.land, N_LAND, "land")
        || read_floats(launcho, f.launch, N_LAUNCH, "launch") || read_floats(guidedo, f.guided, N_GUIDED, "guided")
        || read_floats(gainso, f.gains, N_GAINS, "gains") || read_floats(pido, q.pid, N_PID, "pid")
        || read_floats(modelo, f.model, N_MODEL, "model") || read_floats(cascadeo, cas, 3, "cascade")
        || read_floats(monco, f.monc, N_MONITOR, "monitor") || read_floats(mono, q.mon, 6, "monitor state"))
        return NULL;
    if (PyTuple_GET_SIZE(hooks) != 2) {
        PyErr_SetString(PyExc_ValueError, "hooks: two (wind, rocket)");
        return NULL;
    }
    f.max_speed = max_speed;
    f.noise = noise;
    f.wind_hook = PyTuple_GET_ITEM(hooks, 0);
    f.rocket_hook = PyTuple_GET_ITEM(hooks, 1);
    memcpy(q.x, x17, 13 * sizeof(double));
    memcpy(q.w, x17 + 13, 4 * sizeof(double));
    memcpy(q.est, f.estc + ES_q_w, 14 * sizeof(double));
    memcpy(q.omega, carry, 3 * sizeof(double));
    memcpy(q.accel_ned, carry + 3, 3 * sizeof(double));
    q.baro_innov = carry[6];
    q.land_since = carry[7];
    q.inside_since = carry[8];
    q.path_s = carry[9];
    q.path_speed = carry[10];
    q.saturated = cas[0] != 0.0;
    q.collective = cas[1];
    f.spin_min = cas[2];
    q.tick_t_us = -1;
    memcpy(q.bat, f.batc, sizeof q.bat);
    memcpy(q.bat_at_tick, f.batc, sizeof q.bat);
    q.last_battery_us = (long long)carry[11];
    Rows sens = {NULL, 0, 0}, est = {NULL, 0, 0};
    PyObject *out = run(q, &f, &sens, &est);
    free(sens.d);
    free(est.d);
    return out;
}

/* The loop itself (see the file's comment); the result, with the history rows appended. */
static PyObject *run(Quiet q, Fixed *fp, Rows *sens, Rows *est)
{
    const Fixed f = *fp;
    const double *shift = f.estc + ES_shift_0;
    int monitor_on = f.monc[MO_mode] != 0.0;
    long long steps = 0, ticks = 0;
    int why = STOP_STEPS;
    while (steps < f.max_steps) {
        if (q.t_us >= q.next_control_us) {
            Quiet n = q;
            if (!tick(&n, &f, &why))
                break;
            if (add_history(sens, est, &n, shift, f.estc[ES_on] != 0.0))
                return NULL;
            n.next_control_us += f.period_us;
            memcpy(n.bat_at_tick, n.bat, sizeof n.bat);
            q = n;
            ticks++;
            if (q.t_us >= q.next_battery_us)
                battery_tick(&q, f.batc);
        }
        if (q.held_us >= 0 && q.t_us >= q.held_us) {
            /* simulation.py _sample_wind */
            double a = q.x[3] - q.wind[0], b = q.x[4] - q.wind[1], c = q.x[5] - q.wind[2];
            double air = sqrt(a * a + b * b + c * c);
            PyObject *r = PyObject_CallFunction(f.wind_hook, "Ldd", q.t_us, -q.x[2], air);
            if (r == NULL)
                return NULL;
            long long held;
            if (!PyArg_ParseTuple(r, "dddL", &q.wind[0], &q.wind[1], &q.wind[2], &held)) {
                Py_DECREF(r);
                return NULL;
            }
            Py_DECREF(r);
            q.held_us = held;
            if (held < 0 || held <= q.t_us) {
                why = STOP_WIND; /* a gust: the air changes at every step, which Python steps one by one */
                break;
            }
        }
        /* simulation.py _plain_steps_due and _plain_steps (model.py steps_in_flight) */
        long long k = f.max_steps - steps;
        long long kc = steps_to(q.next_control_us, q.t_us, f.dt_us);
        if (kc < k)
            k = kc;
        if (q.held_us >= 0) {
            long long kw = steps_to(q.held_us, q.t_us, f.dt_us);
            if (kw < k)
                k = kw;
        }
        if (q.rocket_due_us >= 0) {
            long long kr = steps_to(q.rocket_due_us, q.t_us, f.dt_us);
            if (kr < k)
                k = kr;
        }
        if (monitor_on) {
            long long km = steps_to(q.monitor_due_us, q.t_us, f.dt_us);
            if (km < k)
                k = km;
        }
        double x[13], w[4], cmd[4], e9[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, q.wind[0], q.wind[1], q.wind[2]};
        memcpy(x, q.x, sizeof x);
        memcpy(w, q.w, sizeof w);
        for (int i = 0; i < 4; i++) {
            double a = q.throttle[i];
            cmd[i] = !(a > 0.0) ? 0.0 : (a > 1.0 ? f.max_speed : a * f.max_speed);
        }
        double dt = (double)f.dt_us * 1e-6;
        int ok = 1;
        for (long long i = 0; i < k; i++) {
            step_once(x, w, cmd, e9, dt, f.c);
            double sum = 0.0;
            for (int j = 0; j < 13; j++) sum += x[j];
            for (int j = 0; j < 4; j++) sum += w[j];
            if (x[2] >= 0.0 || !isfinite(sum)) {
                ok = 0;
                break;
            }
        }
        if (!ok) {
            why = STOP_PHYSICS; /* the ground or a non-finite state: Python redoes these steps */
            break;
        }
        memcpy(q.x, x, sizeof x);
        memcpy(q.w, w, sizeof w);
        q.t_us += k * f.dt_us;
        steps += k;
        if (q.rocket_due_us >= 0 && q.t_us >= q.rocket_due_us) {
            /* simulation.py _fly_rocket_to: the rocket flies on its own (it does not see the vehicle) */
            PyObject *r = PyObject_CallFunction(f.rocket_hook, "L", q.t_us);
            if (r == NULL)
                return NULL;
            q.rocket_due_us = PyLong_AsLongLong(r);
            Py_DECREF(r);
            if (PyErr_Occurred())
                return NULL;
            if (q.rocket_due_us < 0) {
                why = STOP_ROCKET; /* its impact: the launch monitor's look at it is Python's */
                break;
            }
        }
        if (monitor_on && q.t_us >= q.monitor_due_us) {
            /* simulation.py _next_monitor_us, then the look */
            Quiet n = q;
            if (!monitor_look(&n, &f)) {
                why = STOP_MONITOR; /* the look that ends the vehicle's part: Python makes it */
                break;
            }
            long long due = n.next_control_us;
            while (due <= n.t_us)
                due += (long long)f.monc[MO_period_us];
            n.monitor_due_us = due;
            q = n;
        }
    }
    PyObject *out = result(&q, why, steps, ticks);
    if (out == NULL)
        return NULL;
    PyObject *sb = PyBytes_FromStringAndSize((const char *)sens->d, (Py_ssize_t)(sens->n * sizeof(double)));
    PyObject *eb = PyBytes_FromStringAndSize((const char *)est->d, (Py_ssize_t)(est->n * sizeof(double)));
    PyObject *full = sb && eb ? PyTuple_Pack(3, out, sb, eb) : NULL;
    Py_XDECREF(sb);
    Py_XDECREF(eb);
    Py_DECREF(out);
    return full;
}

static PyMethodDef methods[] = {
    {"quiet_ticks", quiet_ticks, METH_VARARGS, "Quiet flight's ticks and steps at once (see sitl.runtime.quiet)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_quiet",
                                    "Quiet flight in one call (sitl.runtime.quiet; the Python loop is the reference).",
                                    -1, methods};

/* One layout's names as a tuple of str (NULL on failure). */
static PyObject *names_tuple(const char *const *names, Py_ssize_t n)
{
    PyObject *t = PyTuple_New(n);
    if (t == NULL)
        return NULL;
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *u = PyUnicode_FromString(names[i]);
        if (u == NULL) {
            Py_DECREF(t);
            return NULL;
        }
        PyTuple_SET_ITEM(t, i, u);
    }
    return t;
}

PyMODINIT_FUNC PyInit__quiet(void)
{
    PyObject *m = PyModule_Create(&module);
    if (m == NULL)
        return NULL;
    /* The constant blocks' layouts by name (_quiet_layouts.h): quiet.py checks them against its own. */
#define X(name) #name,
    static const char *const sensors[] = {QUIET_SENSORS(X)}, *const land[] = {QUIET_LAND(X)},
                             *const launch[] = {QUIET_LAUNCH(X)}, *const guided[] = {QUIET_GUIDED(X)},
                             *const estimator[] = {QUIET_ESTIMATOR(X)}, *const battery[] = {QUIET_BATTERY(X)},
                             *const monitor[] = {QUIET_MONITOR(X)};
#undef X
    struct { const char *key; const char *const *names; Py_ssize_t n; } blocks[] = {
        {"sensors", sensors, N_SENSORS}, {"land", land, N_LAND}, {"launch", launch, N_LAUNCH},
        {"guided", guided, N_GUIDED}, {"estimator", estimator, N_EST}, {"battery", battery, N_BATTERY},
        {"monitor", monitor, N_MONITOR},
    };
    PyObject *d = PyDict_New();
    if (d == NULL) {
        Py_DECREF(m);
        return NULL;
    }
    for (size_t i = 0; i < sizeof blocks / sizeof blocks[0]; i++) {
        PyObject *t = names_tuple(blocks[i].names, blocks[i].n);
        if (t == NULL || PyDict_SetItemString(d, blocks[i].key, t) < 0) {
            Py_XDECREF(t);
            Py_DECREF(d);
            Py_DECREF(m);
            return NULL;
        }
        Py_DECREF(t);
    }
    if (PyModule_AddObject(m, "LAYOUTS", d) < 0) {
        Py_DECREF(d);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
