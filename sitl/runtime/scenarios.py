"""Scenarios: the states a simulation starts in and resets to.

* ``ground``: on the ground at home, disarmed, STABILIZE, rocket loaded: how a
  real SITL starts (the default);
* ``hover50``: armed in GUIDED, holding 50 m above home with the rocket loaded
  and the rotors at hover speed: the study's initial condition (Eq. 51).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.autopilot.modes import ModeId
from sitl.core.frames import quat_from_euler
from sitl.physics.model import QuadModel, VehicleState
from sitl.physics.vehicle_params import VehicleParams

SCENARIOS = ("ground", "hover50")
HOVER_ALT_M = 50.0


@dataclass(frozen=True, slots=True)
class Scenario:
    """A starting point: physical state, arming, mode."""

    name: str
    state: VehicleState
    armed: bool
    mode: ModeId
    rocket_loaded: bool = True


def make_scenario(name: str, vehicle: VehicleParams, yaw_deg: float = 0.0) -> Scenario:
    """The named scenario for ``vehicle``, nose at ``yaw_deg`` (ValueError if unknown)."""
    q = quat_from_euler(0.0, 0.0, math.radians(yaw_deg))
    if name == "ground":
        return Scenario(name, VehicleState(q_wxyz=q, landed=True), False, ModeId.STABILIZE)
    if name == "hover50":
        model = QuadModel.create(vehicle, rocket_loaded=True)
        state = VehicleState(pos_ned_m=(0.0, 0.0, -HOVER_ALT_M), q_wxyz=q,
                             rotor_radps=model.hover_rotor_speeds())
        return Scenario(name, state, True, ModeId.GUIDED)
    raise ValueError(f"unknown scenario {name!r} (known: {', '.join(SCENARIOS)})")
