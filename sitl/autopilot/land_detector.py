"""The land detector: when the vehicle counts as landed, and when it has lifted off.

Like ArduCopter's, it declares a landing only after the vehicle has been low,
slow and on low thrust (or resting on the ground) for a while, and a liftoff
as soon as it is clearly off the ground.
"""

from __future__ import annotations

import enum

#: Height (m) above which the vehicle counts as flying, and the land detector's limits.
LIFTOFF_ALT_M = 0.2
LAND_DETECT_ALT_M = 0.3
LAND_DETECT_SPEED_MPS = 0.3
LAND_DETECT_S = 0.5
#: "Low thrust": the collective below this fraction of the weight.
LOW_THRUST_FRACTION = 0.8


class Change(enum.Enum):
    """What an update found."""

    NONE = "none"
    LIFTOFF = "liftoff"
    TOUCHDOWN = "touchdown"


class LandDetector:
    """Tracks ``landed`` from height, speed and thrust (see the module docstring)."""

    def __init__(self, landed: bool = True) -> None:
        self.landed = landed
        #: when the current "looks landed" began (µs; None: it does not look landed)
        self.since_us: int | None = None

    def reset(self, landed: bool) -> None:
        self.landed = landed
        self.since_us = None

    def update(self, now_us: int, altitude_m: float, speed_mps: float, collective_n: float,
               weight_n: float, resting: bool) -> Change:
        """One check; ``resting``: the physics says the vehicle sits on the ground."""
        if self.landed:
            if altitude_m > LIFTOFF_ALT_M:
                self.landed = False
                self.since_us = None
                return Change.LIFTOFF
            return Change.NONE
        low_thrust = collective_n < LOW_THRUST_FRACTION * weight_n
        if altitude_m < LAND_DETECT_ALT_M and speed_mps < LAND_DETECT_SPEED_MPS and (low_thrust or resting):
            if self.since_us is None:
                self.since_us = now_us
            if (now_us - self.since_us) * 1e-6 >= LAND_DETECT_S:
                self.landed = True
                return Change.TOUCHDOWN
        else:
            self.since_us = None
        return Change.NONE
