"""Rotors: thrust and drag moment, motor lag, and the allocation from geometry.

Each rotor ``i`` at body position ``r_i`` (FRD, from the reference point)
spinning at ``ω_i`` produces

* thrust ``T_i = k_a ω_i²`` along body -z (up), and
* a drag moment ``±k_m ω_i²`` about body z (sign from its spin direction).

About the centre of mass ``c`` the thrust's torque is ``(r_i − c) × (0, 0, −T_i)
= (−(y_i − c_y) T_i, (x_i − c_x) T_i, 0)``.  Written out for the X frame this
is exactly the study's Eq. 14-16 with L the lever arm.  The allocation matrix
below is computed from those positions, never typed in, so a moved centre of
mass (rocket loaded or not) changes it correctly.

The motor is a first-order lag ``ω̇ = (ω_cmd − ω)/τ``; it is linear, so it is
solved exactly over a step rather than integrated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sitl.core.frames import Vec3
from sitl.physics.vehicle_params import FrameParams, RotorParams

Rotor4 = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class RotorSet:
    """The four rotors about a given centre of mass, ready for the force loop."""

    thrust_coeff: float
    torque_coeff: float
    time_constant_s: float
    max_speed_radps: float
    arm_x_m: Rotor4  # x_i − c_x
    arm_y_m: Rotor4  # y_i − c_y
    yaw_factor: Rotor4

    @classmethod
    def create(cls, frame: FrameParams, rotor: RotorParams, com_frd_m: Vec3) -> "RotorSet":
        """Rotor lever arms about the centre of mass ``com_frd_m``."""
        pos = frame.rotor_positions_frd_m()
        return cls(
            rotor.thrust_coeff_n_per_radps2,
            rotor.torque_coeff_nm_per_radps2,
            rotor.time_constant_s,
            rotor.max_speed_radps,
            tuple(p[0] - com_frd_m[0] for p in pos),  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]
            tuple(p[1] - com_frd_m[1] for p in pos),  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]
            frame.yaw_factors(),
        )

    def wrench(self, omega: Rotor4) -> tuple[Vec3, Vec3]:
        """Body force (FRD, N) and torque about the CoM (FRD, N·m) at rotor speeds ``omega``."""
        ka, km = self.thrust_coeff, self.torque_coeff
        w1, w2, w3, w4 = omega
        s1, s2, s3, s4 = w1 * w1, w2 * w2, w3 * w3, w4 * w4
        t1, t2, t3, t4 = ka * s1, ka * s2, ka * s3, ka * s4
        ax, ay, yf = self.arm_x_m, self.arm_y_m, self.yaw_factor
        return (
            (0.0, 0.0, -(t1 + t2 + t3 + t4)),
            (
                -(ay[0] * t1 + ay[1] * t2 + ay[2] * t3 + ay[3] * t4),
                ax[0] * t1 + ax[1] * t2 + ax[2] * t3 + ax[3] * t4,
                km * (yf[0] * s1 + yf[1] * s2 + yf[2] * s3 + yf[3] * s4),
            ),
        )

    def allocation_matrix(self) -> np.ndarray:
        """4×4 matrix mapping rotor thrusts (N) to [collective up (N), τx, τy, τz (N·m)]."""
        ratio = self.torque_coeff / self.thrust_coeff
        return np.array([
            [1.0, 1.0, 1.0, 1.0],
            [-a for a in self.arm_y_m],
            list(self.arm_x_m),
            [ratio * f for f in self.yaw_factor],
        ])

    def speed_sums(self, omega: Rotor4) -> Vec3:
        """(Σ ω_i, Σ ω_i x_i, Σ ω_i y_i): what the rotor drag needs of the rotor speeds."""
        ax, ay = self.arm_x_m, self.arm_y_m
        return (omega[0] + omega[1] + omega[2] + omega[3],
                ax[0] * omega[0] + ax[1] * omega[1] + ax[2] * omega[2] + ax[3] * omega[3],
                ay[0] * omega[0] + ay[1] * omega[1] + ay[2] * omega[2] + ay[3] * omega[3])

    def speeds_for(self, collective_n: float, torque_frd_nm: Vec3) -> Rotor4:
        """Rotor speeds (rad/s) that produce a wrench, unclamped (used for trim)."""
        thrusts = np.linalg.solve(self.allocation_matrix(), [collective_n, *torque_frd_nm])
        if np.any(thrusts < 0.0):
            raise ValueError(f"wrench needs negative rotor thrust: {thrusts}")
        return tuple(float(math.sqrt(t / self.thrust_coeff)) for t in thrusts)  # type: ignore[return-value]  # a vector built by a generator: mypy sees tuple[float, ...]


def motor_lag(omega: Rotor4, omega_cmd: Rotor4, decay: float) -> Rotor4:
    """Exact first-order lag over an interval: ``ω_cmd + (ω − ω_cmd)·decay``.

    ``decay = exp(−Δt/τ)``.
    """
    return (
        omega_cmd[0] + (omega[0] - omega_cmd[0]) * decay,
        omega_cmd[1] + (omega[1] - omega_cmd[1]) * decay,
        omega_cmd[2] + (omega[2] - omega_cmd[2]) * decay,
        omega_cmd[3] + (omega[3] - omega_cmd[3]) * decay,
    )
