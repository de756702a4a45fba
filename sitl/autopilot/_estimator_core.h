/*
 * The estimator's 400 Hz prediction in C without Python (a translation of
 * sitl/autopilot/estimator_kernel.py, the reference, with the layouts of x, imu and k).
 * Included by _estimator.c and sitl/runtime/_quiet.c.
 */
#ifndef SITL_ESTIMATOR_CORE_H
#define SITL_ESTIMATOR_CORE_H

#include <math.h>

/* out (20): the new x (14), the corrected body rates (3), the acceleration NED (3). */
static void estimator_predict(const double *x, const double *imu, const double *k, double dt, double *out)
{
    double w = x[0], qx = x[1], qy = x[2], qz = x[3];
    double f0 = imu[0], f1 = imu[1], f2 = imu[2];
    double r00 = 1 - 2 * (qy * qy + qz * qz), r01 = 2 * (qx * qy - w * qz), r02 = 2 * (qx * qz + w * qy);
    double r10 = 2 * (qx * qy + w * qz), r11 = 1 - 2 * (qx * qx + qz * qz), r12 = 2 * (qy * qz - w * qx);
    double r20 = 2 * (qx * qz - w * qy), r21 = 2 * (qy * qz + w * qx), r22 = 1 - 2 * (qx * qx + qy * qy);
    double fn = r00 * f0 + r01 * f1 + r02 * f2;
    double fe = r10 * f0 + r11 * f1 + r12 * f2;
    double fd = r20 * f0 + r21 * f1 + r22 * f2;
    double xn = k[0], xe = k[1], xd = k[2];
    double en = 0.0, ee = 0.0, ed = 0.0;
    double nm = sqrt(fn * fn + fe * fe + fd * fd);
    double nx = sqrt(xn * xn + xe * xe + xd * xd);
    if (nm > 0.0 && nx > 0.0 && fabs(nm - nx) < k[7] * nx) {
        double mn = fn / nm, me = fe / nm, md = fd / nm;
        double un = xn / nx, ue = xe / nx, ud = xd / nx;
        double kp = k[4];
        en = kp * (me * ud - md * ue);
        ee = kp * (md * un - mn * ud);
        ed = kp * (mn * ue - me * un);
    }
    double m0 = imu[6], m1 = imu[7], m2 = imu[8];
    double mag_n = r00 * m0 + r01 * m1 + r02 * m2;
    double mag_e = r10 * m0 + r11 * m1 + r12 * m2;
    if (mag_n != 0.0 || mag_e != 0.0) {
        double yaw_err = k[8] - atan2(mag_e, mag_n);
        ed += k[5] * atan2(sin(yaw_err), cos(yaw_err));
    }
    double cx = r00 * en + r10 * ee + r20 * ed;
    double cy = r01 * en + r11 * ee + r21 * ed;
    double cz = r02 * en + r12 * ee + r22 * ed;
    double ki = k[6] * dt;
    double bx = x[10] - ki * cx, by = x[11] - ki * cy, bz = x[12] - ki * cz;
    double p = imu[3] - bx, q = imu[4] - by, r = imu[5] - bz;
    double pc = p + cx, qc = q + cy, rc = r + cz;
    double ang = sqrt(pc * pc + qc * qc + rc * rc) * dt;
    if (ang > 1e-12) {
        double s = sin(0.5 * ang) / (ang / dt);
        double dw = cos(0.5 * ang), dx = pc * s, dy = qc * s, dz = rc * s;
        double nw = w * dw - qx * dx - qy * dy - qz * dz;
        double nxq = w * dx + qx * dw + qy * dz - qz * dy;
        double ny = w * dy - qx * dz + qy * dw + qz * dx;
        double nz = w * dz + qx * dy - qy * dx + qz * dw;
        double n = sqrt(nw * nw + nxq * nxq + ny * ny + nz * nz);
        w = nw / n;
        qx = nxq / n;
        qy = ny / n;
        qz = nz / n;
    }
    double an = fn, ae = fe, ad = fd + k[3] - x[13];
    double h = 0.5 * dt * dt;
    double res[20] = {w, qx, qy, qz,
                      x[4] + x[7] * dt + an * h, x[5] + x[8] * dt + ae * h, x[6] + x[9] * dt + ad * h,
                      x[7] + an * dt, x[8] + ae * dt, x[9] + ad * dt,
                      bx, by, bz, x[13],
                      p, q, r, an, ae, ad};
    for (int i = 0; i < 20; i++) out[i] = res[i];
}

#endif
