"""The estimator's 400 Hz prediction as one function of floats: the reference for its C twin.

:class:`sitl.autopilot.estimator.Estimator` explains the filter; this module is
the part of it that runs every tick (the attitude's complementary filter and
the inertial integration), written on flat tuples so that ``_estimator.c`` can
translate it line for line.  When the extension is built, :func:`predict` is
the compiled one (``SITL_ESTIMATOR=python`` forces this file);
``tests/unit/test_estimator_engines.py`` checks that both agree.

Layouts::

    x (14)   0..3 attitude quaternion (w, x, y, z; body FRD → NED)  4..6 position NED (m)
             7..9 velocity NED (m/s)  10..12 gyro bias (rad/s)  13 down accelerometer bias (m/s²)
    imu (9)  0..2 specific force FRD (m/s²)  3..5 rates FRD (rad/s)  6..8 magnetic field FRD (gauss)
    k (9)    0..2 the specific force expected from the GPS (NED, m/s²)  3 g  4 KP_TILT  5 KP_YAW
             6 KI_BIAS  7 the tilt trust fraction  8 the heading of the earth's field (rad from north)

and it returns ``(14 new x, 3 corrected body rates, 3 acceleration NED)``.
"""

from __future__ import annotations

import math
from typing import Callable

from sitl.core.engines import wants_compiled


def predict(x, imu, k, dt):
    """One tick: correct the attitude toward the accelerometer and compass, integrate (see the module)."""
    w, qx, qy, qz = x[0], x[1], x[2], x[3]
    f0, f1, f2 = imu[0], imu[1], imu[2]
    # R (body → NED) from the quaternion, by rows.
    r00, r01, r02 = 1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - w * qz), 2 * (qx * qz + w * qy)
    r10, r11, r12 = 2 * (qx * qy + w * qz), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - w * qx)
    r20, r21, r22 = 2 * (qx * qz - w * qy), 2 * (qy * qz + w * qx), 1 - 2 * (qx * qx + qy * qy)
    # The specific force in NED, measured (f) and expected from the GPS (k[0..2]).
    fn = r00 * f0 + r01 * f1 + r02 * f2
    fe = r10 * f0 + r11 * f1 + r12 * f2
    fd = r20 * f0 + r21 * f1 + r22 * f2
    xn, xe, xd = k[0], k[1], k[2]
    en = ee = ed = 0.0
    nm = math.sqrt(fn * fn + fe * fe + fd * fd)
    nx = math.sqrt(xn * xn + xe * xe + xd * xd)
    if nm > 0.0 and nx > 0.0 and abs(nm - nx) < k[7] * nx:
        # Rotate the measured direction toward the expected one: e = m̂ × x̂ (NED).
        mn, me, md = fn / nm, fe / nm, fd / nm
        un, ue, ud = xn / nx, xe / nx, xd / nx
        kp = k[4]
        en, ee, ed = kp * (me * ud - md * ue), kp * (md * un - mn * ud), kp * (mn * ue - me * un)
    m0, m1, m2 = imu[6], imu[7], imu[8]
    mag_n = r00 * m0 + r01 * m1 + r02 * m2
    mag_e = r10 * m0 + r11 * m1 + r12 * m2
    if mag_n != 0.0 or mag_e != 0.0:
        yaw_err = k[8] - math.atan2(mag_e, mag_n)
        ed += k[5] * math.atan2(math.sin(yaw_err), math.cos(yaw_err))
    # The correction into the body frame (Rᵀ e); the gyro bias learns from it.
    cx = r00 * en + r10 * ee + r20 * ed
    cy = r01 * en + r11 * ee + r21 * ed
    cz = r02 * en + r12 * ee + r22 * ed
    ki = k[6] * dt
    bx, by, bz = x[10] - ki * cx, x[11] - ki * cy, x[12] - ki * cz
    p, q, r = imu[3] - bx, imu[4] - by, imu[5] - bz
    pc, qc, rc = p + cx, q + cy, r + cz
    # q ← q ⊗ exp(½ ω dt), exactly for a constant rate over the tick.
    ang = math.sqrt(pc * pc + qc * qc + rc * rc) * dt
    if ang > 1e-12:
        s = math.sin(0.5 * ang) / (ang / dt)
        dw, dx, dy, dz = math.cos(0.5 * ang), pc * s, qc * s, rc * s
        w, qx, qy, qz = (w * dw - qx * dx - qy * dy - qz * dz, w * dx + qx * dw + qy * dz - qz * dy,
                         w * dy - qx * dz + qy * dw + qz * dx, w * dz + qx * dy - qy * dx + qz * dw)
        n = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
        w, qx, qy, qz = w / n, qx / n, qy / n, qz / n
    # Navigation: the acceleration (specific force + gravity − the learnt bias), integrated.
    an, ae, ad = fn, fe, fd + k[3] - x[13]
    h = 0.5 * dt * dt
    return (w, qx, qy, qz,
            x[4] + x[7] * dt + an * h, x[5] + x[8] * dt + ae * h, x[6] + x[9] * dt + ad * h,
            x[7] + an * dt, x[8] + ae * dt, x[9] + ad * dt,
            bx, by, bz, x[13],
            p, q, r, an, ae, ad)


#: The interpreted prediction, always available (tests compare the engines with it).
py_predict = predict

predict_fn: Callable = predict
#: "c" when the compiled prediction runs, "python" otherwise.
ENGINE = "python"
if wants_compiled("ESTIMATOR"):
    try:
        from sitl.autopilot._estimator import predict as predict_fn  # type: ignore[no-redef]  # noqa: F401 - the twin
        ENGINE = "c"
    except ImportError:  # not built (no compiler at install time): the same filter, slower
        pass
