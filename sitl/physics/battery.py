"""A LiPo battery: open-circuit voltage from state of charge, sag under load.

The motors draw the aerodynamic power of the rotors, ``P = Σ k_m ω³`` (drag
moment times speed), divided by the electrical efficiency of motor and ESC,
plus a constant avionics current.  The pack is an open-circuit voltage source
(a per-cell LiPo curve) behind an internal resistance R, so the terminal
voltage sags ``V = OCV − I R`` and the current solves ``P = (OCV − I R) I``.

Pure: the caller passes the interval; nothing here reads a clock.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

# Resting voltage of one LiPo cell against state of charge (0..1), a typical
# discharge curve (flat between 20 % and 80 %, steep at both ends).
_SOC = (0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80, 0.90, 1.00)
_CELL_V = (3.30, 3.50, 3.68, 3.74, 3.77, 3.80, 3.84, 3.88, 3.93, 4.00, 4.08, 4.20)
#: The curve (states of charge, cell voltages), for the C twin of the battery tick (sitl/runtime/_quiet.c).
CELL_CURVE = (_SOC, _CELL_V)


@dataclass(frozen=True, slots=True)
class BatteryParams:
    """Pack parameters."""

    cells: int
    capacity_mah: float
    internal_resistance_ohm: float
    power_efficiency: float = 0.75
    avionics_current_a: float = 0.5


@dataclass(frozen=True, slots=True)
class BatteryState:
    """What a battery monitor reports."""

    consumed_mah: float = 0.0
    voltage_v: float = 0.0
    current_a: float = 0.0

    def remaining_fraction(self, params: BatteryParams) -> float:
        """State of charge, 0..1."""
        return max(0.0, 1.0 - self.consumed_mah / params.capacity_mah)


def open_circuit_voltage(params: BatteryParams, soc: float, scale: float = 1.0) -> float:
    """Resting pack voltage (V) at state of charge ``soc`` (clamped to 0..1); ``scale``
    stretches the curve (a full pack at ``scale`` × 4.2 V a cell)."""
    soc = min(max(soc, 0.0), 1.0)
    i = min(max(bisect.bisect_right(_SOC, soc) - 1, 0), len(_SOC) - 2)
    f = (soc - _SOC[i]) / (_SOC[i + 1] - _SOC[i])
    v = params.cells * (_CELL_V[i] + f * (_CELL_V[i + 1] - _CELL_V[i]))
    return v if scale == 1.0 else v * scale


def battery_update(params: BatteryParams, state: BatteryState, shaft_power_w: float,
                   dt_s: float, voltage_scale: float = 1.0) -> BatteryState:
    """Discharge over ``dt_s`` seconds while the rotors absorb ``shaft_power_w``
    (``voltage_scale``: see :func:`open_circuit_voltage`)."""
    ocv = open_circuit_voltage(params, state.remaining_fraction(params), voltage_scale)
    power = max(shaft_power_w, 0.0) / params.power_efficiency + ocv * params.avionics_current_a
    r = params.internal_resistance_ohm
    disc = ocv * ocv - 4.0 * r * power
    # Beyond the pack's maximum power the current saturates at OCV / 2R.
    current = (ocv - math.sqrt(disc)) / (2.0 * r) if disc > 0.0 else ocv / (2.0 * r)
    consumed = state.consumed_mah + current * dt_s / 3.6
    return BatteryState(consumed, ocv - current * r, current)


def rotor_shaft_power_w(torque_coeff_nm_per_radps2: float, rotor_radps: tuple[float, ...]) -> float:
    """Aerodynamic power absorbed by the rotors, Σ k_m ω³ (W)."""
    total = 0.0
    for w in rotor_radps:  # summed in order, as sitl/runtime/_quiet.c does (sum() changed in 3.12)
        total += abs(w) ** 3
    return torque_coeff_nm_per_radps2 * total
