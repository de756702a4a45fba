"""Physical parameters of the vehicle: frozen records the physics reads.

These are plain data.  ``sitl.config`` builds them from a vehicle YAML file;
tests and scripts may build them directly.  Every quantity carries its unit in
its name.  Body-frame vectors are FRD and measured from the quadcopter's own
centre of mass (the "reference point": the centre of the rotor square), so the
rotor positions never change while the centre of mass of the vehicle moves
when the rocket leaves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sitl.core.frames import Vec3
from sitl.physics.battery import BatteryParams
from sitl.physics.motor import Motor

Matrix3 = tuple[Vec3, Vec3, Vec3]


def diag3(xx: float, yy: float, zz: float) -> Matrix3:
    """A diagonal 3×3 matrix as a tuple of rows."""
    return ((xx, 0.0, 0.0), (0.0, yy, 0.0), (0.0, 0.0, zz))


@dataclass(frozen=True, slots=True)
class RotorParams:
    """One rotor and its motor (all four are alike).

    Thrust is ``k_a ω²`` along body -z and the drag moment ``k_m ω²`` about body
    z (the study's Eq. 10 and 12).  The motor follows its commanded speed with a
    first-order lag of time constant ``time_constant_s``.
    """

    thrust_coeff_n_per_radps2: float
    torque_coeff_nm_per_radps2: float
    time_constant_s: float
    max_speed_radps: float

    @property
    def max_thrust_n(self) -> float:
        """Thrust of one rotor at full speed (N)."""
        return self.thrust_coeff_n_per_radps2 * self.max_speed_radps**2


@dataclass(frozen=True, slots=True)
class FrameParams:
    """An X quadcopter in the study's motor numbering.

    Motors sit at ``arm_length_m`` from the centre, at 45° off the nose: 1 front
    right, 2 front left, 3 rear left, 4 rear right.  1 and 3 spin
    counter-clockwise seen from above (their drag moment yaws the body nose
    right, +z in FRD), 2 and 4 clockwise.  This is the structure of the study's
    Eq. 14-16; the study's lever arm ``L`` is the distance from a motor to the
    roll (or pitch) axis, ``arm_length_m · sin 45°``.
    """

    arm_length_m: float

    @property
    def lever_arm_m(self) -> float:
        """The study's L: perpendicular distance from a motor to the roll axis."""
        return self.arm_length_m * math.sqrt(0.5)

    def rotor_positions_frd_m(self) -> tuple[Vec3, Vec3, Vec3, Vec3]:
        """Motor positions (FRD, m) relative to the reference point."""
        d = self.lever_arm_m
        return ((d, d, 0.0), (d, -d, 0.0), (-d, -d, 0.0), (-d, d, 0.0))

    @staticmethod
    def yaw_factors() -> tuple[float, float, float, float]:
        """+1 where the motor's drag moment is +z (nose right) in FRD."""
        return (1.0, -1.0, 1.0, -1.0)


@dataclass(frozen=True, slots=True)
class AeroParams:
    """Airframe and rotor drag, and a constant wind (all zero: the study's Table 2).

    Both act on the air-relative velocity ``v − wind`` resolved in the body
    frame (u, v, w):

    * airframe (parasitic) drag per body axis: ``F = −(c_lin v + c_quad |v| v)``;
    * rotor drag (the H-force and induced drag of RotorPy's ``k_d``, ``k_z``), at
      each rotor i spinning at ω_i: ``F_i = −ω_i (k_xy u, k_xy v, k_z w)``, acting at
      the rotor, so an off-centre rotor also makes a torque.
    """

    linear_drag_frd_n_per_mps: Vec3 = (0.0, 0.0, 0.0)
    quadratic_drag_frd_n_per_mps2: Vec3 = (0.0, 0.0, 0.0)
    wind_ned_mps: Vec3 = (0.0, 0.0, 0.0)
    rotor_drag_xy_n_per_radps_mps: float = 0.0
    rotor_drag_z_n_per_radps_mps: float = 0.0

    @property
    def enabled(self) -> bool:
        """True when any drag coefficient is non-zero (wind alone does nothing)."""
        return (any(self.linear_drag_frd_n_per_mps) or any(self.quadratic_drag_frd_n_per_mps2)
                or self.rotor_drag_xy_n_per_radps_mps != 0.0 or self.rotor_drag_z_n_per_radps_mps != 0.0)


@dataclass(frozen=True, slots=True)
class RocketParams:
    """The rocket: a uniform slender rod along the launcher axis.

    ``drag_area_m2`` is C_d·A for its ballistic flight (0 = no drag).
    """

    mass_kg: float
    length_m: float
    drag_area_m2: float = 0.0
    #: its motor (None: the rocket leaves at a given velocity, as the study's); the mass above includes it
    motor: Motor | None = None
    #: C_d·A (m²) against Mach, ((mach, cda), ...), for the powered flight (empty: ``drag_area_m2``)
    drag_area_mach_m2: tuple[tuple[float, float], ...] = ()

    @property
    def dry_mass_kg(self) -> float:
        """The airframe without the motor."""
        return self.mass_kg - (self.motor.total_kg if self.motor is not None else 0.0)


@dataclass(frozen=True, slots=True)
class LauncherParams:
    """Where the rocket sits and how its launch pushes the quadcopter.

    ``mount_frd_m`` is the rocket's centre of mass while loaded, relative to the
    reference point.  ``elevation_deg`` tilts the launcher axis up from the body
    x axis.  ``recoil_model`` names a model of :mod:`sitl.physics.recoil`
    (``"momentum"``: impulse at the mount point; ``"thesis"``: the study's state
    jump and reaction force).
    """

    mount_frd_m: Vec3
    elevation_deg: float = 0.0
    recoil_model: str = "momentum"
    recoil_fraction: float = 1.0
    pulse_duration_s: float = 0.0
    thesis_window_s: float = 10.0
    #: the velocity of a launch that gives none (fired from a servo output or relay)
    default_velocity_mps: float = 60.0
    #: the launch tube (``tube`` recoil model): its length from the rocket's position to the muzzle,
    #: the friction coefficient on the guide's normal force, and the fraction of the exhaust's
    #: thrust that strikes the airframe while the rocket is in the tube
    tube_length_m: float = 0.0
    tube_friction: float = 0.0
    plume_fraction: float = 0.0

    def direction_frd(self) -> Vec3:
        """Unit vector of the launcher axis in the body frame (FRD)."""
        el = math.radians(self.elevation_deg)
        return (math.cos(el), 0.0, -math.sin(el))


@dataclass(frozen=True, slots=True)
class MassProperties:
    """Mass, centre of mass (FRD, from the reference point) and inertia about it."""

    mass_kg: float
    com_frd_m: Vec3
    inertia_kgm2: Matrix3


@dataclass(frozen=True, slots=True)
class VehicleParams:
    """Everything the physics needs to know about the vehicle and its world.

    ``quad_inertia_kgm2`` is the quadcopter alone (without the rocket) about
    its own centre of mass, the reference point.
    """

    quad_mass_kg: float
    quad_inertia_kgm2: Matrix3
    frame: FrameParams
    rotor: RotorParams
    rocket: RocketParams
    launcher: LauncherParams
    aero: AeroParams = field(default_factory=AeroParams)
    battery: BatteryParams = field(default_factory=lambda: BatteryParams(6, 10000.0, 0.015))
    gravity_mps2: float = 9.81
    air_density_kgm3: float = 1.204
    crash_speed_mps: float = 3.0

    def mass_properties(self, rocket_loaded: bool) -> MassProperties:
        """Mass properties of the quadcopter, with or without the rocket.

        With the rocket, the system's centre of mass moves toward the mount point
        and the inertia about it follows from the parallel-axis theorem, the rocket
        counted as a slender rod along the launcher axis.
        """
        if not rocket_loaded:
            return MassProperties(self.quad_mass_kg, (0.0, 0.0, 0.0), self.quad_inertia_kgm2)
        m_q, m_r = self.quad_mass_kg, self.rocket.mass_kg
        m = m_q + m_r
        r = self.launcher.mount_frd_m
        com = (m_r * r[0] / m, m_r * r[1] / m, m_r * r[2] / m)
        u = self.launcher.direction_frd()
        rod = m_r * self.rocket.length_m**2 / 12.0
        inertia = [[0.0] * 3 for _ in range(3)]
        for i in range(3):
            for j in range(3):
                eye = 1.0 if i == j else 0.0
                # Quadcopter about the system CoM (its own CoM sits at -com).
                dq = (-com[0], -com[1], -com[2])
                iq = self.quad_inertia_kgm2[i][j] + m_q * (
                    eye * (dq[0] ** 2 + dq[1] ** 2 + dq[2] ** 2) - dq[i] * dq[j]
                )
                # Rocket: a rod (inertia rod·(1 - u uᵀ)) at r - com.
                dr = (r[0] - com[0], r[1] - com[1], r[2] - com[2])
                ir = rod * (eye - u[i] * u[j]) + m_r * (
                    eye * (dr[0] ** 2 + dr[1] ** 2 + dr[2] ** 2) - dr[i] * dr[j]
                )
                inertia[i][j] = iq + ir
        return MassProperties(m, com, tuple(tuple(row) for row in inertia))  # type: ignore[arg-type]  # a vector built by a generator: mypy sees tuple[float, ...]
