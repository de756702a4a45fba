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

from sitl.physics.params import Matrix3, VehicleParams
from sitl.physics.rotors import RotorSet


@dataclass(frozen=True, slots=True)
class ControlModel:
    """Mass, inertia and mixer constants of one configuration."""

    mass_kg: float
    inertia_kgm2: Matrix3
    gravity_mps2: float
    rotor_max_thrust_n: float
    #: rows of the inverse allocation: rotor thrust i = Σ_j alloc_inv[i][j]·[T, τx, τy, τz][j]
    alloc_inv: tuple[tuple[float, float, float, float], ...]

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, rocket_loaded: bool) -> "ControlModel":
        """The constants of ``vehicle`` with or without its rocket."""
        mass = vehicle.mass_properties(rocket_loaded)
        rotors = RotorSet.create(vehicle.frame, vehicle.rotor, mass.com_frd_m)
        inv = np.linalg.inv(rotors.allocation_matrix())
        return cls(mass.mass_kg, mass.inertia_kgm2, vehicle.gravity_mps2, vehicle.rotor.max_thrust_n,
                   tuple(tuple(float(x) for x in row) for row in inv))  # type: ignore[arg-type]

    @property
    def weight_n(self) -> float:
        """m g (N)."""
        return self.mass_kg * self.gravity_mps2

    @property
    def hover_throttle(self) -> float:
        """Throttle (0..1) of each rotor at hover (thrust ∝ throttle²)."""
        return (self.weight_n / 4.0 / self.rotor_max_thrust_n) ** 0.5
