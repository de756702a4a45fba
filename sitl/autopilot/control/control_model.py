"""What the autopilot knows about its airframe (its "frame parameters").

The controllers are model-based: torque = I·α, thrust = m·a, rotor thrusts from
the inverse of the allocation matrix.  This record holds those constants for
the current configuration; the autopilot swaps it when the rocket leaves
(thrust compensation for 5 kg before, 4 kg after).  The autopilot is given the
true values, as a well-tuned real vehicle would have learnt them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sitl.physics.vehicle_params import Matrix3, VehicleParams
from sitl.physics.rotors import RotorSet

#: ArduCopter's default MOT_SPIN_MAX: the throttle its mixer calls full, which its rate gains'
#: units are relative to (our mixer uses the whole range; see :func:`rate_output_gain`)
ARDUCOPTER_SPIN_MAX = 0.95


@dataclass(frozen=True, slots=True)
class ControlModel:
    """Mass, inertia and mixer constants of one configuration."""

    mass_kg: float
    inertia_kgm2: Matrix3
    gravity_mps2: float
    rotor_max_thrust_n: float
    #: rows of the inverse allocation: rotor thrust i = Σ_j alloc_inv[i][j]·[T, τx, τy, τz][j]
    alloc_inv: tuple[tuple[float, float, float, float], ...]
    #: angular acceleration (rad/s², body x, y, z) per unit of ArduCopter's normalised rate output
    rate_output_gain: tuple[float, float, float] = (1.0, 1.0, 1.0)
    #: rows of the allocation: [T, τx, τy, τz][i] = Σ_j allocation[i][j]·(rotor thrust j)
    allocation: tuple[tuple[float, float, float, float], ...] = ()

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, rocket_loaded: bool) -> "ControlModel":
        """The constants of ``vehicle`` with or without its rocket."""
        mass = vehicle.mass_properties(rocket_loaded)
        rotors = RotorSet.create(vehicle.frame, vehicle.rotor, mass.com_frd_m)
        alloc = rotors.allocation_matrix()
        inv = np.linalg.inv(alloc)
        return cls(mass.mass_kg, mass.inertia_kgm2, vehicle.gravity_mps2, vehicle.rotor.max_thrust_n,
                   tuple((float(r[0]), float(r[1]), float(r[2]), float(r[3])) for r in inv),
                   rate_output_gain(alloc, vehicle.rotor.max_thrust_n, mass.inertia_kgm2),
                   tuple((float(r[0]), float(r[1]), float(r[2]), float(r[3])) for r in alloc))

    @property
    def weight_n(self) -> float:
        """m g (N)."""
        return self.mass_kg * self.gravity_mps2

    @property
    def hover_throttle(self) -> float:
        """Throttle (0..1) of each rotor at hover (thrust ∝ throttle²)."""
        return (self.weight_n / 4.0 / self.rotor_max_thrust_n) ** 0.5


def rate_output_gain(alloc: np.ndarray, max_thrust_n: float, inertia_kgm2: Matrix3) -> tuple[float, float, float]:
    """Angular acceleration per unit of ArduCopter's normalised roll, pitch and yaw output.

    ArduCopter's mixer (``AP_MotorsMatrix::normalise_rpy_factors``) scales each axis's motor
    factors so that the largest is 0.5: a unit of output moves that motor's thrust by half of its
    largest thrust, the thrust at ``MOT_SPIN_MAX`` (0.95 of full throttle by default, so 0.9025
    of full thrust here: thrust goes with the square), the others in proportion.  The torque
    that makes is ``Σ f_i T a_i`` with ``a_i`` the motor's torque per newton of its thrust (its
    lever arm, or its drag torque for yaw: the allocation's rows), so
    ``0.5 T Σ a_i² / max |a_i|``; divided by the axis's inertia it is the angular acceleration.
    ``alloc`` is the allocation matrix (rows: thrust, τx, τy, τz; a column per rotor).
    """
    t_norm = max_thrust_n * ARDUCOPTER_SPIN_MAX ** 2
    out = []
    for axis in range(3):
        a = [float(v) for v in alloc[axis + 1]]
        peak = max(abs(v) for v in a)
        torque_nm = 0.5 * t_norm * sum(v * v for v in a) / peak if peak > 0.0 else 0.0
        out.append(torque_nm / inertia_kgm2[axis][axis])
    return (out[0], out[1], out[2])
