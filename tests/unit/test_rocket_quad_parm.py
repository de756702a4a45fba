"""``ardupilot/rocket_quad.parm``, the real ArduCopter's parameters for our vehicle, kept true to it.

Its thrust values come from the vehicle's physics (so a change of mass, rotor or propeller
that would make them wrong fails here), and the tune it shares with our own autopilot (the
vehicle file's ``params:``) is the same number in both places.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl.backends.arducopter import ROCKET_QUAD_PARM
from sitl.config import load_vehicle
from sitl.config.parm_file import parse_parm
from sitl.runtime.simulation import Simulation


@pytest.fixture(scope="module")
def parm() -> dict[str, float]:
    settings, problems = parse_parm(ROCKET_QUAD_PARM.read_text(), str(ROCKET_QUAD_PARM))
    assert problems == []
    names = [s.name for s in settings]
    assert len(names) == len(set(names)), "a name set twice"
    return {s.name: s.value for s in settings}


def _arducopter_thrust_demand(parm: dict[str, float], pwm_throttle: float) -> float:
    """ArduCopter's thrust demand (0..1 of the thrust at SPIN_MAX) for a PWM throttle, by its own curve."""
    s, smax, e = parm["MOT_SPIN_MIN"], parm["MOT_SPIN_MAX"], parm["MOT_THST_EXPO"]
    u = (pwm_throttle - s) / (smax - s)
    return (1.0 - e) * u + e * u * u


def test_the_thrust_curve_and_hover_come_from_the_vehicles_rotors(parm):
    v = load_vehicle("default").vehicle
    full_n = 4 * v.rotor.thrust_coeff_n_per_radps2 * v.rotor.max_speed_radps ** 2    # PWM 2000 us
    s, smax, e = parm["MOT_SPIN_MIN"], parm["MOT_SPIN_MAX"], parm["MOT_THST_EXPO"]
    assert (parm["MOT_PWM_MIN"], parm["MOT_PWM_MAX"]) == (1000, 2000)   # our throttle = (PWM - 1000)/1000
    # Our thrust is quadratic in the PWM throttle; ArduCopter's curve between SPIN_MIN and SPIN_MAX
    # must follow it: within 7 % over the flight range, and its slope within 2 % at both hovers.
    u = np.linspace(0.25, 1.0, 200)
    ours = ((s + (smax - s) * u) / smax) ** 2
    its = (1.0 - e) * u + e * u * u
    assert np.max(np.abs(its - ours) / ours) < 0.07
    for mass in (v.mass_properties(True).mass_kg, v.mass_properties(False).mass_kg):
        pwm_hover = math.sqrt(mass * v.gravity_mps2 / full_n)
        uh = (pwm_hover - s) / (smax - s)
        slope_ours = 2.0 * (s + (smax - s) * uh) * (smax - s) / smax ** 2
        slope_its = (1.0 - e) + 2.0 * e * uh
        assert slope_its == pytest.approx(slope_ours, rel=0.02)
    # The loaded hover in ArduCopter's units: the demand its curve gives the PWM that hovers 5 kg.
    pwm_hover = math.sqrt(v.mass_properties(True).mass_kg * v.gravity_mps2 / full_n)
    assert parm["MOT_THST_HOVER"] == pytest.approx(_arducopter_thrust_demand(parm, pwm_hover), abs=0.005)
    assert parm["MOT_HOVER_LEARN"] == 2   # and it learns the 4 kg hover after the launch
    # No battery compensation: our rotor speed does not sag with the voltage.
    assert parm["MOT_BAT_VOLT_MAX"] == 0


def test_the_frame_and_the_launcher_servo_are_ours(parm):
    sim = Simulation(load_vehicle("default").vehicle, autopilot=False, seed=1)
    assert (parm["FRAME_CLASS"], parm["FRAME_TYPE"]) == (1, 1)   # quad X: ARDUCOPTER_TO_ROTOR's order
    ch = sim.launcher.params.get_int("LNCH_SERVO_CH")
    assert parm[f"SERVO{ch}_FUNCTION"] == 0          # a plain output DO_SET_SERVO can drive
    assert parm[f"SERVO{ch}_MAX"] >= 1900 > sim.launcher.params.get("LNCH_SERVO_PWM") > parm[f"SERVO{ch}_TRIM"]


def test_what_both_autopilots_share_is_one_number(parm):
    cfg = load_vehicle("default")
    sim = Simulation(cfg.vehicle, param_overrides=cfg.param_overrides, seed=1)
    shared = [n for n in parm if n in sim.params.names]
    # The rate-loop tune, the battery failsafes and the idle spins at least.
    assert {"ATC_RAT_YAW_P", "ATC_RAT_YAW_I", "BATT_CAPACITY", "BATT_LOW_VOLT", "BATT_CRT_VOLT",
            "MOT_SPIN_ARM", "MOT_SPIN_MIN", "ANGLE_MAX", "SIM_BATT_VOLTAGE"} <= set(shared)
    for name in shared:
        assert sim.params.get(name) == pytest.approx(parm[name], rel=1e-6), name
