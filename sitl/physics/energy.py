"""Mechanical energy of a rigid body (J), for telemetry and tests.

Potential energy is measured from home (``down = 0``), as the study does with
its launch altitude h0: E_p = m g h.  The specific total (J/kg) is what the
study's Table 7 prints as "joules" (it is in J/kg; see docs/thesis.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from sitl.core.frames import Vec3
from sitl.physics.vehicle_params import Matrix3


@dataclass(frozen=True, slots=True)
class Energy:
    """Kinetic, potential, rotational and total energy (J) and total per kg (J/kg)."""

    kinetic_j: float
    potential_j: float
    rotational_j: float
    total_j: float
    specific_j_per_kg: float


def mechanical_energy(mass_kg: float, inertia_kgm2: Matrix3, gravity_mps2: float,
                      pos_ned_m: Vec3, vel_ned_mps: Vec3, omega_frd_radps: Vec3) -> Energy:
    """Energy of a body of mass ``mass_kg`` and inertia ``inertia_kgm2`` (about its CoM)."""
    vn, ve, vd = vel_ned_mps
    kinetic = 0.5 * mass_kg * (vn * vn + ve * ve + vd * vd)
    potential = mass_kg * gravity_mps2 * (-pos_ned_m[2])
    p, q, r = omega_frd_radps
    (a, b, c), (d, e, f), (g, h, i) = inertia_kgm2
    rotational = 0.5 * (p * (a * p + b * q + c * r) + q * (d * p + e * q + f * r) + r * (g * p + h * q + i * r))
    total = kinetic + potential + rotational
    return Energy(kinetic, potential, rotational, total, total / mass_kg)
