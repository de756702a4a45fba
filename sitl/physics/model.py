"""The quadcopter model: a pure function from actuator inputs to a new state.

Like ArduPilot SITL's ``Aircraft::update(input)``, :func:`step` takes the state,
the motor throttles and a time step and returns the next state.  It never sees
a socket, a clock, a configuration file or a random number generator.

One step:

1. throttles (0..1 per motor) become commanded rotor speeds ``throttle · ω_max``
   (so thrust grows with throttle², like an ESC with a speed governor);
2. the rotor speeds follow their lag exactly; RK4 samples the resulting wrench
   at the start, middle and end of the step;
   (airframe and rotor drag act on the velocity relative to the wind, when on);
3. ground contact: the vehicle rests on the ground plane (``down = 0``) while the
   thrust cannot lift it, and never sinks through it;
4. a non-finite result is refused: the old state is returned with
   :attr:`StepStatus.NONFINITE`, so nobody ever sees NaN telemetry.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

from sitl.core.frames import Quat, Vec3, euler_from_quat, quat_from_euler
from sitl.physics import kernel
from sitl.physics.vehicle_params import MassProperties, VehicleParams
from sitl.physics.rigid_body import BodyConstants
from sitl.physics.rotors import Rotor4, RotorSet, motor_lag

_NO_WRENCH = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class VehicleState(NamedTuple):
    """The physical state of the (quadcopter + rocket) body.

    Positions and velocities are those of the current centre of mass, NED, from
    home; the ground is at ``down = 0``.  Immutable; a NamedTuple rather than a
    frozen dataclass because one is made every physics step and the tuple is
    made four times faster.
    """

    pos_ned_m: Vec3 = (0.0, 0.0, 0.0)
    vel_ned_mps: Vec3 = (0.0, 0.0, 0.0)
    q_wxyz: Quat = (1.0, 0.0, 0.0, 0.0)
    omega_frd_radps: Vec3 = (0.0, 0.0, 0.0)
    rotor_radps: Rotor4 = (0.0, 0.0, 0.0, 0.0)
    landed: bool = False

    def euler_rad(self) -> Vec3:
        """(roll, pitch, yaw) in radians, Z-Y-X, derived for telemetry."""
        return euler_from_quat(self.q_wxyz)

    @property
    def altitude_m(self) -> float:
        """Height above home (m, up positive)."""
        return -self.pos_ned_m[2]

    def as_x13(self) -> tuple[float, ...]:
        """The 13-element rigid-body vector of :mod:`sitl.physics.rigid_body`."""
        return (*self.pos_ned_m, *self.vel_ned_mps, *self.q_wxyz, *self.omega_frd_radps)

    @classmethod
    def from_x13(cls, x: Sequence[float], rotor_radps: Rotor4, landed: bool = False) -> "VehicleState":
        """Inverse of :meth:`as_x13`."""
        return cls(
            (x[0], x[1], x[2]), (x[3], x[4], x[5]), (x[6], x[7], x[8], x[9]),
            (x[10], x[11], x[12]), rotor_radps, landed,
        )

    def is_finite(self) -> bool:
        """True when every number in the state is finite."""
        return math.isfinite(sum(self.as_x13()) + sum(self.rotor_radps))


@dataclass(frozen=True, slots=True)
class ExternalWrench:
    """A force and torque beside the rotors', constant over a step (FRD, about the CoM)."""

    force_frd_n: Vec3 = (0.0, 0.0, 0.0)
    torque_frd_nm: Vec3 = (0.0, 0.0, 0.0)


class StepStatus(enum.Enum):
    """How a physics step ended."""

    OK = "ok"
    NONFINITE = "non-finite state"


class StepResult(NamedTuple):
    """A new state and what happened during the step."""

    state: VehicleState
    status: StepStatus = StepStatus.OK
    #: vertical speed (m/s, down positive) at the moment of touchdown, if any.
    touchdown_speed_mps: float | None = None
    #: angle between the body's z axis and the vertical at touchdown (degrees; 180 upside down)
    touchdown_tilt_deg: float | None = None


@dataclass(frozen=True, slots=True)
class QuadModel:
    """The constants of one mass configuration (rocket loaded or not).

    Built by :meth:`create` from :class:`VehicleParams`; rebuilt when the rocket
    leaves, because mass, centre of mass, inertia and lever arms all change.
    """

    params: VehicleParams
    mass: MassProperties
    body: BodyConstants
    rotors: RotorSet
    #: everything the step kernel needs, packed (see sitl.physics.kernel)
    constants: tuple[float, ...]

    @classmethod
    def create(cls, params: VehicleParams, rocket_loaded: bool) -> "QuadModel":
        """The model of ``params`` with or without its rocket."""
        mass = params.mass_properties(rocket_loaded)
        body = BodyConstants.create(mass.mass_kg, mass.inertia_kgm2, params.gravity_mps2, params.aero)
        rotors = RotorSet.create(params.frame, params.rotor, mass.com_frd_m)
        a = params.aero
        constants = kernel.pack_constants(
            body.inv_mass, body.gravity_mps2, body.inertia_kgm2, body.inertia_inv,
            rotors.thrust_coeff, rotors.torque_coeff, rotors.time_constant_s,
            rotors.arm_x_m, rotors.arm_y_m, rotors.yaw_factor, a.enabled,
            a.linear_drag_frd_n_per_mps, a.quadratic_drag_frd_n_per_mps2,
            a.rotor_drag_xy_n_per_radps_mps, a.rotor_drag_z_n_per_radps_mps)
        return cls(params, mass, body, rotors, constants)

    @property
    def weight_n(self) -> float:
        """m g (N)."""
        return self.mass.mass_kg * self.params.gravity_mps2

    def hover_rotor_speeds(self) -> Rotor4:
        """Rotor speeds (rad/s) whose thrust balances the weight with zero torque."""
        return self.rotors.speeds_for(self.weight_n, (0.0, 0.0, 0.0))

    def hover_throttles(self) -> Rotor4:
        """Throttles (0..1) that hold :meth:`hover_rotor_speeds` at steady state."""
        m = self.rotors.max_speed_radps
        return tuple(w / m for w in self.hover_rotor_speeds())  # type: ignore[return-value]  # a vector built by a generator: mypy sees tuple[float, ...]


def commanded_speeds(throttle: Sequence[float], max_speed_radps: float) -> Rotor4:
    """Throttles clamped to [0, 1] (a non-finite one counts as 0) → speeds (rad/s)."""
    # ``not t > 0`` is also true for NaN.  Written out: this runs every physics step.
    m = max_speed_radps
    a, b, c, d = throttle
    return (0.0 if not a > 0.0 else (m if a > 1.0 else a * m), 0.0 if not b > 0.0 else (m if b > 1.0 else b * m),
            0.0 if not c > 0.0 else (m if c > 1.0 else c * m), 0.0 if not d > 0.0 else (m if d > 1.0 else d * m))


def level_attitude(q_wxyz: Quat) -> Quat:
    """The attitude with roll and pitch removed, yaw kept."""
    return quat_from_euler(0.0, 0.0, euler_from_quat(q_wxyz)[2])


def step(state: VehicleState, throttle: Sequence[float], dt_s: float, model: QuadModel,
         external: ExternalWrench | None = None, wind_ned_mps: Vec3 | None = None) -> StepResult:
    """Advance the vehicle by ``dt_s`` seconds under motor ``throttle`` (4 values, 0..1).

    ``wind_ned_mps``: the air's velocity the drag acts in (default: the vehicle's
    constant wind, :attr:`AeroParams.wind_ned_mps`); it matters only with drag on.
    """
    rotors = model.rotors
    cmd = commanded_speeds(throttle, rotors.max_speed_radps)
    wind = model.params.aero.wind_ned_mps if wind_ned_mps is None else wind_ned_mps
    e = ((*_NO_WRENCH, *wind) if external is None
         else (*external.force_frd_n, *external.torque_frd_nm, *wind))
    if state.landed:
        w_end = motor_lag(state.rotor_radps, cmd, math.exp(-dt_s / rotors.time_constant_s))
        force = rotors.wrench(w_end)[0]
        if not _can_lift(state.q_wxyz, (force[0] + e[0], force[1] + e[1], force[2] + e[2]), model.weight_n):
            # Resting on the ground: only the rotors move.
            return StepResult(state._replace(rotor_radps=w_end))
    return _result(kernel.rk4_step(state.as_x13(), state.rotor_radps, cmd, e, dt_s, model.constants), state)


def steps_in_flight(state: VehicleState, throttle: Sequence[float], dt_s: float, model: QuadModel, n: int,
                    wind_ned_mps: Vec3 | None = None) -> tuple[StepResult, int]:
    """Up to ``n`` calls of :func:`step` at once for a vehicle in the air with no external wrench:
    the same state, in one call of the kernel.  Returns the last step's result and how many ran
    (fewer than ``n`` when the ground was reached or the state stopped being finite)."""
    if state.landed:
        raise ValueError("steps_in_flight: the vehicle is on the ground (use step)")
    rotors = model.rotors
    cmd = commanded_speeds(throttle, rotors.max_speed_radps)
    wind = model.params.aero.wind_ned_mps if wind_ned_mps is None else wind_ned_mps
    x, k = kernel.rk4_steps(state.as_x13(), state.rotor_radps, cmd, (*_NO_WRENCH, *wind), dt_s, model.constants, n)
    return _result(x, state), k


def _result(x: Sequence[float], before: VehicleState) -> StepResult:
    """The kernel's 17 numbers as the step's result: the new state, on the ground if it got
    there, or ``before`` kept if the numbers are not finite."""
    if not math.isfinite(sum(x)):
        return StepResult(before, StepStatus.NONFINITE)
    new = VehicleState((x[0], x[1], x[2]), (x[3], x[4], x[5]), (x[6], x[7], x[8], x[9]),
                       (x[10], x[11], x[12]), (x[13], x[14], x[15], x[16]), False)
    if x[2] >= 0.0:
        return _touch_ground(new, before)
    return StepResult(new)


def _can_lift(q: Quat, force_frd_n: Vec3, weight_n: float) -> bool:
    """True when the upward component of the body force exceeds the weight."""
    w, qx, qy, qz = q
    f_down = (2 * (qx * qz - w * qy) * force_frd_n[0] + 2 * (qy * qz + w * qx) * force_frd_n[1]
              + (1 - 2 * (qx * qx + qy * qy)) * force_frd_n[2])
    return -f_down > weight_n


def _touch_ground(new: VehicleState, old: VehicleState) -> StepResult:
    """Put a vehicle that reached the ground plane at rest on it."""
    touchdown = None if old.landed else max(new.vel_ned_mps[2], 0.0)
    _, qx, qy, _ = new.q_wxyz
    tilt = math.degrees(math.acos(max(-1.0, min(1.0, 1.0 - 2.0 * (qx * qx + qy * qy)))))
    rest = VehicleState(
        (new.pos_ned_m[0], new.pos_ned_m[1], 0.0), (0.0, 0.0, 0.0),
        level_attitude(new.q_wxyz), (0.0, 0.0, 0.0), new.rotor_radps, landed=True,
    )
    return StepResult(rest, StepStatus.OK, touchdown, None if touchdown is None else tilt)
