"""Offboard control: an outside controller's command, in place of or on top of the cascade's.

Two forms, each what a real vehicle takes over MAVLink from a companion computer:

* :class:`RateThrust`: body rates and a collective thrust, as ``SET_ATTITUDE_TARGET`` with its
  attitude ignored (``type_mask`` bit 7): the autopilot's rate loops track the rates, the
  position and attitude loops stand aside.
* :class:`OutputResidual`: added to what the whole cascade asks for, in the units of its own
  outputs (the roll, pitch and yaw rate loops' normalised output, ArduCopter's -1..1, and the
  collective as a fraction of the vehicle's weight), as ``SET_ACTUATOR_CONTROL_TARGET``'s
  controls are.  A zero residual is the cascade exactly.

Either goes through the cascade's own mixer, so the rotors' limits (``MOT_SPIN_MIN``, full
thrust) hold whatever is asked.  Nothing here keeps time: the command holds until replaced.
"""

from __future__ import annotations

from dataclasses import dataclass

from sitl.autopilot.control.attitude import mix
from sitl.autopilot.control.cascade import ControlCascade
from sitl.autopilot.control.control_model import ControlModel
from sitl.core.frames import Vec3


@dataclass(frozen=True, slots=True)
class RateThrust:
    """Body-rate target (FRD, rad/s) and collective thrust (fraction 0..1 of the rotors' full thrust)."""

    rates_frd_radps: Vec3
    thrust_fraction: float


@dataclass(frozen=True, slots=True)
class OutputResidual:
    """Added to the cascade's output: roll, pitch, yaw in normalised rate-loop output (ArduCopter's
    units: 1 is the whole authority of the axis) and the collective as a fraction of the weight."""

    rpy_output: Vec3
    collective_weight_fraction: float


OffboardCommand = RateThrust | OutputResidual


def offboard_throttles(command: OffboardCommand, cascade: ControlCascade, baseline: tuple[float, ...] | None,
                       omega_frd_radps: Vec3, model: ControlModel, dt_s: float) -> tuple[float, float, float, float]:
    """Rotor throttles (0..1) for ``command``; ``baseline`` is the cascade's own this tick (a residual's)."""
    if isinstance(command, OutputResidual):
        assert baseline is not None
        # What the cascade's throttles make (thrust ∝ throttle²), plus the residual.
        t_max = model.rotor_max_thrust_n
        thrusts = [t_max * u * u for u in baseline]
        wrench = [sum(a * f for a, f in zip(row, thrusts)) for row in model.allocation]
        collective = wrench[0] + command.collective_weight_fraction * model.weight_n
        b, inertia = model.rate_output_gain, model.inertia_kgm2
        u = command.rpy_output
        torque: Vec3 = (wrench[1] + inertia[0][0] * b[0] * u[0],
                        wrench[2] + inertia[1][1] * b[1] * u[1],
                        wrench[3] + inertia[2][2] * b[2] * u[2])
    else:
        collective = command.thrust_fraction * 4.0 * model.rotor_max_thrust_n
        torque = cascade.attitude.torque(command.rates_frd_radps, omega_frd_radps, model, dt_s, cascade.saturated)
    throttles, cascade.saturated = mix(max(0.0, collective), torque, model, cascade.spin_min)
    cascade.last_collective_n = collective
    return throttles
