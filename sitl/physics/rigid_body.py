"""Newton–Euler rigid-body dynamics in NED/FRD.

The state vector ``x`` is a tuple of 13 floats::

    x[0:3]   pos_ned_m        position of the centre of mass, NED, from home
    x[3:6]   vel_ned_mps      velocity of the centre of mass, NED
    x[6:10]  q_wxyz           attitude, body (FRD) → world (NED)
    x[10:13] omega_frd_radps  body angular rate, FRD

Equations (the study's Eq. 17-27 written in full, not linearised)::

    m ξ̈ = R F_frd + m g e_down
    I ω̇ + ω × (I ω) = τ_frd
    q̇ = ½ q ⊗ (0, ω)

``F_frd`` is every non-gravitational force (rotor thrust, drag, recoil) in the
body frame and ``τ_frd`` every torque about the centre of mass.  The full
gyroscopic term ``ω × Iω`` is kept (the study drops it in Eq. 28-30).

Pure: floats in, floats out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.core.frames import Vec3
from sitl.physics.vehicle_params import AeroParams, Matrix3

State13 = tuple[float, ...]


def invert3(m: Matrix3) -> Matrix3:
    """Inverse of a 3×3 matrix (raises ``ValueError`` if singular)."""
    (a, b, c), (d, e, f), (g, h, i) = m
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if det == 0.0 or not math.isfinite(det):
        raise ValueError(f"singular inertia matrix {m!r}")
    s = 1.0 / det
    return (
        ((e * i - f * h) * s, (c * h - b * i) * s, (b * f - c * e) * s),
        ((f * g - d * i) * s, (a * i - c * g) * s, (c * d - a * f) * s),
        ((d * h - e * g) * s, (b * g - a * h) * s, (a * e - b * d) * s),
    )


@dataclass(frozen=True, slots=True)
class BodyConstants:
    """Constants of the rigid-body equations, precomputed once per mass change."""

    mass_kg: float
    inertia_kgm2: Matrix3
    inertia_inv: Matrix3
    gravity_mps2: float
    aero: AeroParams
    inv_mass: float
    aero_enabled: bool

    @classmethod
    def create(cls, mass_kg: float, inertia_kgm2: Matrix3, gravity_mps2: float,
               aero: AeroParams) -> "BodyConstants":
        """Build the constants, inverting the inertia matrix."""
        return cls(mass_kg, inertia_kgm2, invert3(inertia_kgm2), gravity_mps2, aero,
                   1.0 / mass_kg, aero.enabled)


NO_WIND: Vec3 = (0.0, 0.0, 0.0)
#: Σ ω_i, Σ ω_i x_i, Σ ω_i y_i of the rotors (see RotorSet.speed_sums): none turning.
NO_ROTORS: Vec3 = (0.0, 0.0, 0.0)


def air_velocity_frd(x: State13, wind_ned_mps: Vec3) -> Vec3:
    """The air-relative velocity of state ``x`` in the body frame: Rᵀ (v − wind)."""
    w, qx, qy, qz = x[6], x[7], x[8], x[9]
    vn, ve, vd = x[3] - wind_ned_mps[0], x[4] - wind_ned_mps[1], x[5] - wind_ned_mps[2]
    u = (1 - 2 * (qy * qy + qz * qz)) * vn + 2 * (qx * qy + w * qz) * ve + 2 * (qx * qz - w * qy) * vd
    v = 2 * (qx * qy - w * qz) * vn + (1 - 2 * (qx * qx + qz * qz)) * ve + 2 * (qy * qz + w * qx) * vd
    s = 2 * (qx * qz + w * qy) * vn + 2 * (qy * qz - w * qx) * ve + (1 - 2 * (qx * qx + qy * qy)) * vd
    return (u, v, s)


def aero_force_frd(x: State13, aero: AeroParams, wind_ned_mps: Vec3 | None = None) -> Vec3:
    """Airframe drag (FRD, N) on the air-relative velocity of state ``x`` (the rotors' aside)."""
    u, v, s = air_velocity_frd(x, aero.wind_ned_mps if wind_ned_mps is None else wind_ned_mps)
    cl, cq = aero.linear_drag_frd_n_per_mps, aero.quadratic_drag_frd_n_per_mps2
    return (
        -(cl[0] * u + cq[0] * abs(u) * u),
        -(cl[1] * v + cq[1] * abs(v) * v),
        -(cl[2] * s + cq[2] * abs(s) * s),
    )


def aero_wrench(x: State13, aero: AeroParams, wind_ned_mps: Vec3, rotor_sums: Vec3) -> tuple[Vec3, Vec3]:
    """Airframe and rotor drag: force (FRD, N) and torque about the CoM (FRD, N·m).

    ``rotor_sums`` = (Σ ω_i, Σ ω_i x_i, Σ ω_i y_i): the rotor drag of rotor i is
    ``−ω_i D (u, v, w)`` with D = diag(k_xy, k_xy, k_z), at the rotor (x_i, y_i, 0).
    """
    u, v, s = air_velocity_frd(x, wind_ned_mps)
    cl, cq = aero.linear_drag_frd_n_per_mps, aero.quadratic_drag_frd_n_per_mps2
    kd, kz = aero.rotor_drag_xy_n_per_radps_mps, aero.rotor_drag_z_n_per_radps_mps
    sw, swx, swy = rotor_sums
    force = (
        -(cl[0] * u + cq[0] * abs(u) * u) - kd * sw * u,
        -(cl[1] * v + cq[1] * abs(v) * v) - kd * sw * v,
        -(cl[2] * s + cq[2] * abs(s) * s) - kz * sw * s,
    )
    # Σ r_i × F_i with r_i = (x_i, y_i, 0) and F_i = −ω_i (kd u, kd v, kz w).
    torque = (-kz * s * swy, kz * s * swx, kd * (u * swy - v * swx))
    return force, torque


def derivative(x: State13, wrench: tuple[Vec3, Vec3], body: BodyConstants, wind_ned_mps: Vec3 = NO_WIND,
               rotor_sums: Vec3 = NO_ROTORS) -> State13:
    """Time derivative of the 13-state ``x`` under ``wrench = (force_frd_n, torque_frd_nm)``,
    with the drag of ``body.aero`` in ``wind_ned_mps`` added when it is on."""
    force_frd_n, torque_frd_nm = wrench
    vn, ve, vd = x[3], x[4], x[5]
    w, qx, qy, qz = x[6], x[7], x[8], x[9]
    p, q, r = x[10], x[11], x[12]
    fx, fy, fz = force_frd_n
    if body.aero_enabled:
        (ax, ay, az), (atx, aty, atz) = aero_wrench(x, body.aero, wind_ned_mps, rotor_sums)
        fx, fy, fz = fx + ax, fy + ay, fz + az
        torque_frd_nm = (torque_frd_nm[0] + atx, torque_frd_nm[1] + aty, torque_frd_nm[2] + atz)
    inv_m = body.inv_mass
    # R F / m + g: the rotation matrix written out from the quaternion.
    an = ((1 - 2 * (qy * qy + qz * qz)) * fx + 2 * (qx * qy - w * qz) * fy + 2 * (qx * qz + w * qy) * fz) * inv_m
    ae = (2 * (qx * qy + w * qz) * fx + (1 - 2 * (qx * qx + qz * qz)) * fy + 2 * (qy * qz - w * qx) * fz) * inv_m
    ad = (2 * (qx * qz - w * qy) * fx + 2 * (qy * qz + w * qx) * fy + (1 - 2 * (qx * qx + qy * qy)) * fz) * inv_m
    ad += body.gravity_mps2
    # Euler's equation with the full gyroscopic term: ω̇ = I⁻¹ (τ − ω × Iω).
    (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = body.inertia_kgm2
    hx = i00 * p + i01 * q + i02 * r
    hy = i10 * p + i11 * q + i12 * r
    hz = i20 * p + i21 * q + i22 * r
    mx = torque_frd_nm[0] - (q * hz - r * hy)
    my = torque_frd_nm[1] - (r * hx - p * hz)
    mz = torque_frd_nm[2] - (p * hy - q * hx)
    (j00, j01, j02), (j10, j11, j12), (j20, j21, j22) = body.inertia_inv
    return (
        vn, ve, vd,
        an, ae, ad,
        0.5 * (-qx * p - qy * q - qz * r),
        0.5 * (w * p + qy * r - qz * q),
        0.5 * (w * q - qx * r + qz * p),
        0.5 * (w * r + qx * q - qy * p),
        j00 * mx + j01 * my + j02 * mz,
        j10 * mx + j11 * my + j12 * mz,
        j20 * mx + j21 * my + j22 * mz,
    )
