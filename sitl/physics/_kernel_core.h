/*
 * The physics step in C without Python: the rotor wrench, the drag, the rigid-body derivative and
 * one RK4 step (a translation of sitl/physics/kernel.py, the reference).  Included by _kernel.c
 * (the Python functions) and sitl/runtime/_quiet.c (the batched control ticks).
 */
#ifndef SITL_KERNEL_CORE_H
#define SITL_KERNEL_CORE_H

#include <math.h>

#define N_CONSTANTS 44
#define N_EXTERNAL 9

/* Rotor wrench plus the external one: out = fx, fy, fz, tx, ty, tz (body frame), then the
   rotor speed sums sum(w), sum(w x), sum(w y) the rotor drag needs. */
static void wrench(double w1, double w2, double w3, double w4, const double *c, const double *e, double *out)
{
    double ka = c[20];
    double s1 = w1 * w1, s2 = w2 * w2, s3 = w3 * w3, s4 = w4 * w4;
    double t1 = ka * s1, t2 = ka * s2, t3 = ka * s3, t4 = ka * s4;
    out[0] = e[0];
    out[1] = e[1];
    out[2] = -(t1 + t2 + t3 + t4) + e[2];
    out[3] = -(c[27] * t1 + c[28] * t2 + c[29] * t3 + c[30] * t4) + e[3];
    out[4] = c[23] * t1 + c[24] * t2 + c[25] * t3 + c[26] * t4 + e[4];
    out[5] = c[21] * (c[31] * s1 + c[32] * s2 + c[33] * s3 + c[34] * s4) + e[5];
    out[6] = w1 + w2 + w3 + w4;
    out[7] = c[23] * w1 + c[24] * w2 + c[25] * w3 + c[26] * w4;
    out[8] = c[27] * w1 + c[28] * w2 + c[29] * w3 + c[30] * w4;
}

/* Airframe and rotor drag (force, torque; body frame) on the air-relative velocity, added to d[0..5]. */
static void drag(const double *x, const double *f, const double *e, const double *c, double *d)
{
    double w = x[6], qx = x[7], qy = x[8], qz = x[9];
    double vn = x[3] - e[6], ve = x[4] - e[7], vd = x[5] - e[8];
    double u = (1 - 2 * (qy * qy + qz * qz)) * vn + 2 * (qx * qy + w * qz) * ve + 2 * (qx * qz - w * qy) * vd;
    double v = 2 * (qx * qy - w * qz) * vn + (1 - 2 * (qx * qx + qz * qz)) * ve + 2 * (qy * qz + w * qx) * vd;
    double s = 2 * (qx * qz + w * qy) * vn + 2 * (qy * qz - w * qx) * ve + (1 - 2 * (qx * qx + qy * qy)) * vd;
    double kd = c[42], kz = c[43], sw = f[6], swx = f[7], swy = f[8];
    d[0] -= c[36] * u + c[39] * fabs(u) * u + kd * sw * u;
    d[1] -= c[37] * v + c[40] * fabs(v) * v + kd * sw * v;
    d[2] -= c[38] * s + c[41] * fabs(s) * s + kz * sw * s;
    d[3] -= kz * s * swy;
    d[4] += kz * s * swx;
    d[5] += kd * (u * swy - v * swx);
}

/* dx/dt of the 13-state rigid body under the body wrench f (9 values from wrench()), in the wind e[6..8]. */
static void deriv(const double *x, const double *f, const double *e, const double *c, double *d)
{
    double w = x[6], qx = x[7], qy = x[8], qz = x[9];
    double p = x[10], q = x[11], r = x[12];
    double g[6] = {f[0], f[1], f[2], f[3], f[4], f[5]};
    if (c[35] != 0.0)
        drag(x, f, e, c, g);
    double fx = g[0], fy = g[1], fz = g[2], tx = g[3], ty = g[4], tz = g[5];
    double im = c[0];
    double an = ((1 - 2 * (qy * qy + qz * qz)) * fx + 2 * (qx * qy - w * qz) * fy + 2 * (qx * qz + w * qy) * fz) * im;
    double ae = (2 * (qx * qy + w * qz) * fx + (1 - 2 * (qx * qx + qz * qz)) * fy + 2 * (qy * qz - w * qx) * fz) * im;
    double ad = (2 * (qx * qz - w * qy) * fx + 2 * (qy * qz + w * qx) * fy + (1 - 2 * (qx * qx + qy * qy)) * fz) * im;
    ad += c[1];
    double hx = c[2] * p + c[3] * q + c[4] * r;
    double hy = c[5] * p + c[6] * q + c[7] * r;
    double hz = c[8] * p + c[9] * q + c[10] * r;
    double mx = tx - (q * hz - r * hy);
    double my = ty - (r * hx - p * hz);
    double mz = tz - (p * hy - q * hx);
    d[0] = x[3];
    d[1] = x[4];
    d[2] = x[5];
    d[3] = an;
    d[4] = ae;
    d[5] = ad;
    d[6] = 0.5 * (-qx * p - qy * q - qz * r);
    d[7] = 0.5 * (w * p + qy * r - qz * q);
    d[8] = 0.5 * (w * q - qx * r + qz * p);
    d[9] = 0.5 * (w * r + qx * q - qy * p);
    d[10] = c[11] * mx + c[12] * my + c[13] * mz;
    d[11] = c[14] * mx + c[15] * my + c[16] * mz;
    d[12] = c[17] * mx + c[18] * my + c[19] * mz;
}

/* One step in place: x (13) and the rotor speeds w (4) advance by dt under cmd. */
static void step_once(double *x, double *w, const double *cmd, const double *e, double dt, const double *c)
{
    double half = exp(-0.5 * dt / c[22]);
    double full = half * half;
    double mid[4], end[4];
    for (int i = 0; i < 4; i++) {
        mid[i] = cmd[i] + (w[i] - cmd[i]) * half;
        end[i] = cmd[i] + (w[i] - cmd[i]) * full;
    }
    double fa[9], fb[9], fc[9];
    wrench(w[0], w[1], w[2], w[3], c, e, fa);
    wrench(mid[0], mid[1], mid[2], mid[3], c, e, fb);
    wrench(end[0], end[1], end[2], end[3], c, e, fc);

    double h = 0.5 * dt, k1[13], k2[13], k3[13], k4[13], y[13];
    deriv(x, fa, e, c, k1);
    for (int i = 0; i < 13; i++) y[i] = x[i] + h * k1[i];
    deriv(y, fb, e, c, k2);
    for (int i = 0; i < 13; i++) y[i] = x[i] + h * k2[i];
    deriv(y, fb, e, c, k3);
    for (int i = 0; i < 13; i++) y[i] = x[i] + dt * k3[i];
    deriv(y, fc, e, c, k4);
    double s = dt / 6.0;
    for (int i = 0; i < 13; i++) x[i] = x[i] + s * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    /* Renormalise the quaternion: RK4 drifts off the unit sphere by O(dt^5) a step. */
    double qn = sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]);
    if (qn > 0.0) {
        x[6] /= qn;
        x[7] /= qn;
        x[8] /= qn;
        x[9] /= qn;
    }
    for (int i = 0; i < 4; i++) w[i] = end[i];
}

#endif
