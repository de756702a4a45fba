"""The per-step numerical kernel: rotor lag, rotor wrench, rigid body, RK4.

This is the hot loop (1000 calls per simulated second), written with floats
and tuples of floats only.  This file is the reference.  ``_kernel.c`` is its
line-for-line C translation, built as an optional extension when the package
is installed (a C compiler is needed; without one the install still succeeds):
when it is importable :func:`rk4_step` is the C one, about four times faster
per step; otherwise, or with ``SITL_KERNEL=python`` in the environment, this
interpreted code runs.  ``tests/unit/test_kernel.py`` checks both agree.
(numba compiled this same code at first, but its LLVM runtime alone costs
about 140 MB of memory, above the 150 MB the whole simulator may use.)

The equations are those of :mod:`sitl.physics.rigid_body` and
:mod:`sitl.physics.rotors` (which remain the readable reference and are used
off the hot path); the constants arrive packed in one tuple, see
:func:`pack_constants`.

Constants tuple layout (indices)::

    0 1/m   1 g   2..10 I (rows)   11..19 I⁻¹ (rows)   20 k_a   21 k_m   22 τ_motor
    23..26 arm x (x_i − c_x)   27..30 arm y (y_i − c_y)   31..34 yaw factors
    35 aero on (0/1)   36..38 linear drag (FRD)   39..41 quadratic drag (FRD)
    42 rotor drag k_xy   43 rotor drag k_z

The external input ``e`` is 9 floats: a wrench (fx, fy, fz, tx, ty, tz; FRD,
about the CoM, constant over the step) and the wind (NED, m/s) the drag acts
in.  With aero off (constant 35 = 0) the wind is not read and the step is the
rigid body's alone.
"""

from __future__ import annotations

import math

from sitl.core.engines import wants_compiled

N_CONSTANTS = 44
N_EXTERNAL = 9


def pack_constants(inv_mass: float, gravity: float, inertia, inertia_inv, thrust_coeff: float,
                   torque_coeff: float, time_constant: float, arm_x, arm_y, yaw_factor,
                   aero_on: bool, lin_drag, quad_drag, rotor_drag_xy: float = 0.0,
                   rotor_drag_z: float = 0.0) -> tuple[float, ...]:
    """The kernel's constants as one flat tuple of floats."""
    out = [inv_mass, gravity]
    out += [float(v) for row in inertia for v in row]
    out += [float(v) for row in inertia_inv for v in row]
    out += [thrust_coeff, torque_coeff, time_constant]
    out += [float(v) for v in arm_x] + [float(v) for v in arm_y] + [float(v) for v in yaw_factor]
    out += [1.0 if aero_on else 0.0] + [float(v) for v in lin_drag] + [float(v) for v in quad_drag]
    out += [rotor_drag_xy, rotor_drag_z]
    assert len(out) == N_CONSTANTS
    return tuple(float(v) for v in out)


def _wrench(w1, w2, w3, w4, c, e):
    """Rotor wrench plus the external one ``e[0:6]``, body frame, and the rotor speed sums
    (Σ ω, Σ ω x, Σ ω y) the rotor drag needs."""
    ka = c[20]
    s1, s2, s3, s4 = w1 * w1, w2 * w2, w3 * w3, w4 * w4
    t1, t2, t3, t4 = ka * s1, ka * s2, ka * s3, ka * s4
    fz = -(t1 + t2 + t3 + t4) + e[2]
    tx = -(c[27] * t1 + c[28] * t2 + c[29] * t3 + c[30] * t4) + e[3]
    ty = c[23] * t1 + c[24] * t2 + c[25] * t3 + c[26] * t4 + e[4]
    tz = c[21] * (c[31] * s1 + c[32] * s2 + c[33] * s3 + c[34] * s4) + e[5]
    sw = w1 + w2 + w3 + w4
    swx = c[23] * w1 + c[24] * w2 + c[25] * w3 + c[26] * w4
    swy = c[27] * w1 + c[28] * w2 + c[29] * w3 + c[30] * w4
    return e[0], e[1], fz, tx, ty, tz, sw, swx, swy


def _drag(x3, x4, x5, w, qx, qy, qz, f, e, c):
    """Airframe and rotor drag (force, torque; body frame) on the air-relative velocity
    (see sitl.physics.rigid_body.aero_wrench); ``f`` from :func:`_wrench`."""
    vn, ve, vd = x3 - e[6], x4 - e[7], x5 - e[8]
    u = (1 - 2 * (qy * qy + qz * qz)) * vn + 2 * (qx * qy + w * qz) * ve + 2 * (qx * qz - w * qy) * vd
    v = 2 * (qx * qy - w * qz) * vn + (1 - 2 * (qx * qx + qz * qz)) * ve + 2 * (qy * qz + w * qx) * vd
    s = 2 * (qx * qz + w * qy) * vn + 2 * (qy * qz - w * qx) * ve + (1 - 2 * (qx * qx + qy * qy)) * vd
    kd, kz, sw, swx, swy = c[42], c[43], f[6], f[7], f[8]
    return (-(c[36] * u + c[39] * abs(u) * u + kd * sw * u),
            -(c[37] * v + c[40] * abs(v) * v + kd * sw * v),
            -(c[38] * s + c[41] * abs(s) * s + kz * sw * s),
            -kz * s * swy, kz * s * swx, kd * (u * swy - v * swx))


def _deriv(x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12, f, e, c):
    """dx/dt of the 13-state rigid body (see sitl.physics.rigid_body.derivative);
    ``f`` from :func:`_wrench`, the wind in ``e[6:9]``."""
    fx, fy, fz, tx, ty, tz = f[0], f[1], f[2], f[3], f[4], f[5]
    w, qx, qy, qz = x6, x7, x8, x9
    p, q, r = x10, x11, x12
    if c[35] != 0.0:
        d = _drag(x3, x4, x5, w, qx, qy, qz, f, e, c)
        fx, fy, fz, tx, ty, tz = fx + d[0], fy + d[1], fz + d[2], tx + d[3], ty + d[4], tz + d[5]
    im = c[0]
    an = ((1 - 2 * (qy * qy + qz * qz)) * fx + 2 * (qx * qy - w * qz) * fy + 2 * (qx * qz + w * qy) * fz) * im
    ae = (2 * (qx * qy + w * qz) * fx + (1 - 2 * (qx * qx + qz * qz)) * fy + 2 * (qy * qz - w * qx) * fz) * im
    ad = (2 * (qx * qz - w * qy) * fx + 2 * (qy * qz + w * qx) * fy + (1 - 2 * (qx * qx + qy * qy)) * fz) * im
    ad += c[1]
    hx = c[2] * p + c[3] * q + c[4] * r
    hy = c[5] * p + c[6] * q + c[7] * r
    hz = c[8] * p + c[9] * q + c[10] * r
    mx = tx - (q * hz - r * hy)
    my = ty - (r * hx - p * hz)
    mz = tz - (p * hy - q * hx)
    return (x3, x4, x5, an, ae, ad,
            0.5 * (-qx * p - qy * q - qz * r), 0.5 * (w * p + qy * r - qz * q),
            0.5 * (w * q - qx * r + qz * p), 0.5 * (w * r + qx * q - qy * p),
            c[11] * mx + c[12] * my + c[13] * mz,
            c[14] * mx + c[15] * my + c[16] * mz,
            c[17] * mx + c[18] * my + c[19] * mz)


def specific_force(x, w, e, c):
    """What an accelerometer reads in state ``x`` with rotor speeds ``w``: the body-frame
    non-gravitational force (rotors, ``e``'s external force, drag) over the mass (m/s²)."""
    f = _wrench(w[0], w[1], w[2], w[3], c, e)
    fx, fy, fz = f[0], f[1], f[2]
    if c[35] != 0.0:
        d = _drag(x[3], x[4], x[5], x[6], x[7], x[8], x[9], f, e, c)
        fx, fy, fz = fx + d[0], fy + d[1], fz + d[2]
    im = c[0]
    return (fx * im, fy * im, fz * im)


def rk4_step(x, w0, cmd, e, dt, c):
    """One step: returns (13 rigid-body states..., 4 rotor speeds) as a 17-tuple.

    ``x`` 13-tuple state, ``w0`` and ``cmd`` rotor speeds now and commanded
    (rad/s), ``e`` the external wrench and the wind (9-tuple, see the module docstring),
    ``dt`` seconds, ``c`` :func:`pack_constants`.  The motor lag is solved
    exactly; RK4 samples the wrench at t, t + dt/2 and t + dt.
    """
    half = math.exp(-0.5 * dt / c[22])
    full = half * half
    m1 = cmd[0] + (w0[0] - cmd[0]) * half
    m2 = cmd[1] + (w0[1] - cmd[1]) * half
    m3 = cmd[2] + (w0[2] - cmd[2]) * half
    m4 = cmd[3] + (w0[3] - cmd[3]) * half
    e1 = cmd[0] + (w0[0] - cmd[0]) * full
    e2 = cmd[1] + (w0[1] - cmd[1]) * full
    e3 = cmd[2] + (w0[2] - cmd[2]) * full
    e4 = cmd[3] + (w0[3] - cmd[3]) * full
    fa = _wrench(w0[0], w0[1], w0[2], w0[3], c, e)
    fb = _wrench(m1, m2, m3, m4, c, e)
    fc = _wrench(e1, e2, e3, e4, c, e)
    h = 0.5 * dt
    (a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12) = x
    k1 = _deriv(a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12, fa, e, c)
    k2 = _deriv(a0 + h * k1[0], a1 + h * k1[1], a2 + h * k1[2], a3 + h * k1[3], a4 + h * k1[4],
                a5 + h * k1[5], a6 + h * k1[6], a7 + h * k1[7], a8 + h * k1[8], a9 + h * k1[9],
                a10 + h * k1[10], a11 + h * k1[11], a12 + h * k1[12], fb, e, c)
    k3 = _deriv(a0 + h * k2[0], a1 + h * k2[1], a2 + h * k2[2], a3 + h * k2[3], a4 + h * k2[4],
                a5 + h * k2[5], a6 + h * k2[6], a7 + h * k2[7], a8 + h * k2[8], a9 + h * k2[9],
                a10 + h * k2[10], a11 + h * k2[11], a12 + h * k2[12], fb, e, c)
    k4 = _deriv(a0 + dt * k3[0], a1 + dt * k3[1], a2 + dt * k3[2], a3 + dt * k3[3], a4 + dt * k3[4],
                a5 + dt * k3[5], a6 + dt * k3[6], a7 + dt * k3[7], a8 + dt * k3[8], a9 + dt * k3[9],
                a10 + dt * k3[10], a11 + dt * k3[11], a12 + dt * k3[12], fc, e, c)
    s = dt / 6.0
    n0 = a0 + s * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
    n1 = a1 + s * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    n2 = a2 + s * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    n3 = a3 + s * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
    n4 = a4 + s * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
    n5 = a5 + s * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
    n6 = a6 + s * (k1[6] + 2.0 * k2[6] + 2.0 * k3[6] + k4[6])
    n7 = a7 + s * (k1[7] + 2.0 * k2[7] + 2.0 * k3[7] + k4[7])
    n8 = a8 + s * (k1[8] + 2.0 * k2[8] + 2.0 * k3[8] + k4[8])
    n9 = a9 + s * (k1[9] + 2.0 * k2[9] + 2.0 * k3[9] + k4[9])
    n10 = a10 + s * (k1[10] + 2.0 * k2[10] + 2.0 * k3[10] + k4[10])
    n11 = a11 + s * (k1[11] + 2.0 * k2[11] + 2.0 * k3[11] + k4[11])
    n12 = a12 + s * (k1[12] + 2.0 * k2[12] + 2.0 * k3[12] + k4[12])
    # Renormalise the quaternion: RK4 drifts off the unit sphere by O(dt⁵) a step.
    qn = math.sqrt(n6 * n6 + n7 * n7 + n8 * n8 + n9 * n9)
    if qn > 0.0:
        n6, n7, n8, n9 = n6 / qn, n7 / qn, n8 / qn, n9 / qn
    return (n0, n1, n2, n3, n4, n5, n6, n7, n8, n9, n10, n11, n12, e1, e2, e3, e4)


_python_rk4_step = rk4_step


def rk4_steps(x, w0, cmd, e, dt, c, n):
    """Up to ``n`` steps under the same ``cmd`` and ``e``: ``(17-tuple, steps taken)``.

    It stops early after a step that reaches the ground (``x[2] >= 0``) or leaves
    a state that is not finite: the caller handles those.  The same floats as ``n``
    calls of :func:`rk4_step`, without the interpreter between them.
    """
    k = 0
    y = (*x, *w0)
    while k < n:
        y = _python_rk4_step(y[:13], y[13:], cmd, e, dt, c)
        k += 1
        if y[2] >= 0.0 or not math.isfinite(sum(y)):
            break
    return y, k


#: The interpreted kernel, always available (tests compare the engines with it).
py_rk4_step = rk4_step
py_rk4_steps = rk4_steps
py_specific_force = specific_force

#: Which engine runs :func:`rk4_step`: "c" or "python".
ENGINE = "python"
if wants_compiled("KERNEL"):
    try:
        # The compiled twins replace the references of the same names (the no-redef is the point).
        from sitl.physics._kernel import rk4_step, rk4_steps, specific_force  # type: ignore[no-redef]  # noqa: F811
        ENGINE = "c"
    except ImportError:  # not built (no compiler at install time): same physics, slower
        pass
