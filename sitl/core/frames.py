"""Frames and attitude conventions, in one place.

Conventions used everywhere in this package
-------------------------------------------
* World frame: **NED** (north, east, down), origin at home, the ground plane at
  ``down = 0``.
* Body frame: **FRD** (forward, right, down), origin at the centre of mass.
* Quaternions are **scalar first** ``(w, x, y, z)`` (MAVLink's order) and rotate
  body vectors into the world: ``v_ned = R(q) @ v_frd``.
* Euler angles are the aerospace Z-Y-X sequence (yaw ψ, then pitch θ, then roll
  φ), so ``R = Rz(ψ) Ry(θ) Rx(φ)``, the study's Eq. 3.  Positive pitch is nose up,
  positive roll is right wing down, positive yaw is nose right (clockwise seen
  from above).

The study's frames
------------------
The study (sections 3.1-3.2) writes its equations in a frame whose z axis points
*up* (gravity is ``-m g`` along z, Eq. 23) with x forward; its body frame has the
thrust along +z.  Right-handedness makes its y axis point left.  So::

    x_study =  north        φ_study =  φ
    y_study = -east         θ_study = -θ
    z_study = -down         ψ_study = -ψ

The study's post-launch attitude η' = [0, -30°, 0] (Eq. 52) is therefore a
pitch of **+30° (nose up)** in our convention; its own rotation matrix (Eq. 55)
confirms this, although the text calls it a "downward pitch".  The conversion
functions at the bottom of this module are the only place that mapping lives.

Hot-path helpers work on plain tuples of floats: at 1 kHz, building NumPy arrays
for 3-vectors costs more than the arithmetic.
"""

from __future__ import annotations

import math
from typing import Sequence

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]

#: Identity attitude (level, nose north).
Q_IDENTITY: Quat = (1.0, 0.0, 0.0, 0.0)


def quat_multiply(a: Sequence[float], b: Sequence[float]) -> Quat:
    """Hamilton product ``a ⊗ b`` (both ``(w, x, y, z)``)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def quat_conjugate(q: Sequence[float]) -> Quat:
    """Conjugate (the inverse of a unit quaternion)."""
    w, x, y, z = q
    return (w, -x, -y, -z)


def quat_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> Quat:
    """Quaternion of the Z-Y-X Euler angles (roll φ, pitch θ, yaw ψ), radians."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def euler_from_quat(q: Sequence[float]) -> Vec3:
    """Z-Y-X Euler angles ``(roll, pitch, yaw)`` in radians of a unit quaternion.

    Pitch is clamped to ±90° at the singularity; yaw is in (-π, π].
    """
    w, x, y, z = q
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    pitch = math.copysign(math.pi / 2.0, s) if abs(s) >= 1.0 else math.asin(s)
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return (roll, pitch, yaw)


def rotation_matrix(q: Sequence[float]) -> tuple[Vec3, Vec3, Vec3]:
    """Rows of R(q), the body-to-world (FRD → NED) rotation matrix."""
    w, x, y, z = q
    return (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def body_to_ned(q: Sequence[float], v_frd: Sequence[float]) -> Vec3:
    """Rotate a body (FRD) vector into the world (NED) frame."""
    r0, r1, r2 = rotation_matrix(q)
    a, b, c = v_frd
    return (
        r0[0] * a + r0[1] * b + r0[2] * c,
        r1[0] * a + r1[1] * b + r1[2] * c,
        r2[0] * a + r2[1] * b + r2[2] * c,
    )


def ned_to_body(q: Sequence[float], v_ned: Sequence[float]) -> Vec3:
    """Rotate a world (NED) vector into the body (FRD) frame (Rᵀ v)."""
    r0, r1, r2 = rotation_matrix(q)
    a, b, c = v_ned
    return (
        r0[0] * a + r1[0] * b + r2[0] * c,
        r0[1] * a + r1[1] * b + r2[1] * c,
        r0[2] * a + r1[2] * b + r2[2] * c,
    )


def cross(a: Sequence[float], b: Sequence[float]) -> Vec3:
    """Cross product of two 3-vectors."""
    return (
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )


def across(u_ned: Sequence[float]) -> tuple[Vec3, Vec3]:
    """Two unit vectors across the unit direction ``u_ned``: to its right (horizontal; east for a
    vertical ``u``) and above it (``right × u``), the frame pointing and thrust errors are drawn in."""
    n = math.hypot(u_ned[0], u_ned[1])
    r: Vec3 = (-u_ned[1] / n, u_ned[0] / n, 0.0) if n > 1e-9 else (0.0, 1.0, 0.0)   # u x down, normalised
    return r, cross(r, u_ned)


def ned_to_study(v_ned: Sequence[float]) -> Vec3:
    """A world vector in NED to the study's x-forward, y-left, z-up frame."""
    return (v_ned[0], -v_ned[1], -v_ned[2])


def euler_to_study(euler_frd_rad: Sequence[float]) -> Vec3:
    """Our (roll, pitch, yaw) to the study's (φ, θ, ψ)."""
    return (euler_frd_rad[0], -euler_frd_rad[1], -euler_frd_rad[2])
