"""The reward: a cost integrated over the agent's step, and a penalty for ending in a crash.

Each step of ``dt_s`` seconds earns, from the simulation's *true* state after the step::

    r = -dt_s * (height · h + position · d + tilt · θ + effort · e)  -  crash · [crashed or over-tilted]

* ``h`` (m): the height lost below the setpoint, max(0, setpoint altitude - altitude);
* ``d`` (m): the distance from the setpoint (3-D);
* ``θ`` (rad): the tilt, the angle between the body's z axis and the vertical;
* ``e`` (1): the action's mean square (each component is -1..1), the control effort;
* the crash penalty once, on the step that terminates the episode by a crash (a touchdown
  ArduCopter's crash check would call one) or a tilt past the limit.

The costs are integrals over time (m·s, rad·s), so the return does not depend on the agent's rate.
A returned episode's sum is minus its weighted integral and penalty: 0 is a perfect, motionless hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Mapping


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's terms (see the module docstring); each is 0 or more."""

    height: float = 1.0       # per metre of height lost, per second
    position: float = 0.5     # per metre from the setpoint, per second
    tilt: float = 1.0         # per radian of tilt, per second
    effort: float = 0.05      # per unit of the action's mean square, per second
    crash: float = 100.0      # once, on a crash or a tilt past the limit

    @classmethod
    def from_mapping(cls, m: Mapping[str, Any] | "RewardWeights" | None) -> "RewardWeights":
        """From a mapping of some of the weights (ValueError naming an unknown or bad key)."""
        if m is None:
            return cls()
        if isinstance(m, RewardWeights):
            return m
        known = {f.name for f in fields(cls)}
        out = {}
        for key, value in m.items():
            if key not in known:
                raise ValueError(f"reward.{key}: unknown weight (known: {', '.join(sorted(known))})")
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"reward.{key}: expected a finite number >= 0, got {value!r}")
            out[key] = float(value)
        return cls(**out)


def step_reward(w: RewardWeights, dt_s: float, height_loss_m: float, distance_m: float, tilt_rad: float,
                effort: float, crashed: bool) -> float:
    """The reward of one step (see the module docstring)."""
    cost = w.height * height_loss_m + w.position * distance_m + w.tilt * tilt_rad + w.effort * effort
    return -dt_s * cost - (w.crash if crashed else 0.0)
