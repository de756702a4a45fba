"""The International Standard Atmosphere (ISO 2533) in the troposphere, and the speed of sound.

Used by the barometer, the rocket's drag and Mach number, and the air density
the aerodynamics act in.  Heights are geopotential metres above mean sea level.
"""

from __future__ import annotations

import math

SEA_LEVEL_PRESSURE_PA = 101325.0
SEA_LEVEL_TEMPERATURE_K = 288.15
LAPSE_RATE_K_PER_M = 0.0065
GAS_CONSTANT_J_PER_KGK = 287.05287
GRAVITY_MPS2 = 9.80665
GAMMA_AIR = 1.4
#: g / (R L): the exponent of the pressure law, 5.25588
_EXPONENT = GRAVITY_MPS2 / (GAS_CONSTANT_J_PER_KGK * LAPSE_RATE_K_PER_M)
#: Above this the troposphere ends (the formulas below stop holding).
TROPOPAUSE_M = 11000.0


def temperature_k(alt_m: float) -> float:
    """Air temperature (K) at ``alt_m`` above mean sea level."""
    return SEA_LEVEL_TEMPERATURE_K - LAPSE_RATE_K_PER_M * min(alt_m, TROPOPAUSE_M)


def pressure_pa(alt_m: float) -> float:
    """Static pressure (Pa) at ``alt_m`` above mean sea level."""
    t = temperature_k(alt_m)
    return SEA_LEVEL_PRESSURE_PA * (t / SEA_LEVEL_TEMPERATURE_K) ** _EXPONENT


def density_kgm3(alt_m: float) -> float:
    """Air density (kg/m³) at ``alt_m``."""
    return pressure_pa(alt_m) / (GAS_CONSTANT_J_PER_KGK * temperature_k(alt_m))


def speed_of_sound_mps(alt_m: float) -> float:
    """The speed of sound (m/s) at ``alt_m``: √(γ R T)."""
    return math.sqrt(GAMMA_AIR * GAS_CONSTANT_J_PER_KGK * temperature_k(alt_m))


def altitude_m(pressure: float) -> float:
    """The inverse of :func:`pressure_pa`: the ISA altitude (m AMSL) of a static pressure (Pa)."""
    ratio = pressure / SEA_LEVEL_PRESSURE_PA
    return SEA_LEVEL_TEMPERATURE_K / LAPSE_RATE_K_PER_M * (1.0 - ratio ** (1.0 / _EXPONENT))
