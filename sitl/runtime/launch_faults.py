"""How a real launch goes wrong: the simulator's launch faults, in ArduPilot's ``SIM_`` style.

Each ignition draws its faults from these parameters (all off by default):

``SIM_LNCH_MISF``
    probability of a misfire: the igniter fires, the motor does not light, the
    rocket stays in the tube (the launcher's break-wire reports no departure);
``SIM_LNCH_HANG`` / ``SIM_LNCH_HANG_S``
    probability of a hang-fire, and its longest delay (s): the motor lights after
    a delay drawn uniformly in (0, ``SIM_LNCH_HANG_S``], whatever the vehicle is
    doing by then;
``SIM_LNCH_CATO`` / ``SIM_LNCH_CATO_I``
    probability of a CATO (the motor bursts): no rocket flight, the rocket's mass
    is gone as debris and the airframe takes ``SIM_LNCH_CATO_I`` N·s along the
    tube, backwards, at the launcher's mount;
``SIM_LNCH_VSD``
    the rocket's speed off the launcher scatters by this 1σ (% of it);
``SIM_LNCH_PNT``
    the launcher fires crooked: a pointing error of this 1σ (deg) about each axis
    across the tube (the tip-off at the tube's exit of a real launcher shows as
    the same kind of error in this point-mass flight).

A motor-driven rocket (the ``tube`` model) can also:

``SIM_LNCH_STUCK`` / ``SIM_LNCH_STUCK_S``
    stick in the tube for ``SIM_LNCH_STUCK_S`` seconds (0: for good): its thrust
    pushes the vehicle along the tube, at the mount, and the vehicle's mass does not
    drop; let go, the rocket leaves with what is left of its burn;
``SIM_LNCH_SHORT`` / ``SIM_LNCH_SHORT_F``
    burn short: the thrust stops at ``SIM_LNCH_SHORT_F`` of the burn time (the
    propellant left stays in the motor); cut inside the tube, the rocket sticks;
``SIM_LNCH_MISAL``
    fly with its thrust this many degrees off its axis, toward a direction drawn
    around it (a nozzle set askew).

On an impulsive launch (no motor) these three do nothing.

The draws come from a random stream of their own, seeded from the simulation's
seed, so a seeded run repeats its faults and enabling a fault does not change
the sensor noise or the turbulence of that run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sitl.core.params import ParamDef, ParamStore
from sitl.physics.impact_prediction import LaunchError

PARAMS = (
    ParamDef("SIM_LNCH_MISF", 0.0, 0.0, 1.0, "", "Launch fault: probability of a misfire (no ignition)"),
    ParamDef("SIM_LNCH_HANG", 0.0, 0.0, 1.0, "", "Launch fault: probability of a hang-fire (late ignition)"),
    ParamDef("SIM_LNCH_HANG_S", 3.0, 0.01, 60.0, "s", "Launch fault: longest hang-fire delay"),
    ParamDef("SIM_LNCH_CATO", 0.0, 0.0, 1.0, "", "Launch fault: probability of a CATO (the motor bursts)"),
    ParamDef("SIM_LNCH_CATO_I", 5.0, 0.0, 200.0, "N.s", "Launch fault: a CATO's impulse on the airframe"),
    ParamDef("SIM_LNCH_VSD", 0.0, 0.0, 50.0, "%", "Launch fault: 1-sigma scatter of the rocket's speed"),
    ParamDef("SIM_LNCH_PNT", 0.0, 0.0, 30.0, "deg", "Launch fault: 1-sigma pointing error of the launcher"),
    ParamDef("SIM_LNCH_STUCK", 0.0, 0.0, 1.0, "", "Launch fault: probability the rocket sticks in the tube"),
    ParamDef("SIM_LNCH_STUCK_S", 1.0, 0.0, 60.0, "s", "Launch fault: how long it sticks (0: for good)"),
    ParamDef("SIM_LNCH_SHORT", 0.0, 0.0, 1.0, "", "Launch fault: probability the motor burns short"),
    ParamDef("SIM_LNCH_SHORT_F", 0.5, 0.0, 1.0, "", "Launch fault: the share of the burn a short motor makes"),
    ParamDef("SIM_LNCH_MISAL", 0.0, 0.0, 20.0, "deg", "Launch fault: the motor's thrust misalignment"),
)

#: Mixed into the simulation's seed for the faults' own stream ("LNCH").
STREAM_TAG = 0x4C4E4348


@dataclass(frozen=True, slots=True)
class FaultDraw:
    """What one ignition does: ``kind`` "ok", "misfire", "hang_fire" (after ``delay_s``) or "cato",
    and how the rocket leaves (``error``)."""

    kind: str
    delay_s: float = 0.0
    error: LaunchError = LaunchError()
    #: a motor's faults: how long it sticks in the tube (None: it does not; 0: for good), the share of
    #: its burn it makes (1: all), its thrust's misalignment and the direction of it around the axis (rad)
    stuck_s: float | None = None
    burn_fraction: float = 1.0
    misalign_rad: float = 0.0
    misalign_azimuth_rad: float = 0.0

    def describe(self) -> str:
        """For people and the launch report: "" for a clean launch."""
        parts = []
        if self.kind == "hang_fire":
            parts.append(f"hang-fire {self.delay_s:.2f} s")
        elif self.kind != "ok":
            parts.append(self.kind)
        if self.stuck_s is not None:
            parts.append(f"stuck in the tube {self.stuck_s:.2f} s" if self.stuck_s > 0 else "stuck in the tube")
        if self.burn_fraction < 1.0:
            parts.append(f"burnt short at {100.0 * self.burn_fraction:.0f} %")
        if self.misalign_rad:
            parts.append(f"thrust {math.degrees(self.misalign_rad):.1f} deg off its axis")
        e = self.error
        if e.speed_factor != 1.0:
            parts.append(f"speed {100.0 * (e.speed_factor - 1.0):+.1f} %")
        if e.pitch_rad or e.yaw_rad:
            parts.append(f"pointing {math.degrees(e.pitch_rad):+.2f} deg up, {math.degrees(e.yaw_rad):+.2f} deg right")
        return ", ".join(parts)


class LaunchFaults:
    """The SIM_LNCH_* draws of one simulation (see the module docstring)."""

    def __init__(self, params: ParamStore, seed: int) -> None:
        self.params = params
        self.reseed(seed)

    def reseed(self, seed: int) -> None:
        """Start the faults' stream for a run seeded ``seed``."""
        self._rng = np.random.default_rng((int(seed), STREAM_TAG))

    def draw(self) -> FaultDraw:
        """One ignition's faults.  Six numbers are drawn every time, whatever is enabled, so that
        changing one probability leaves the other draws of a seeded run where they were."""
        p = self.params
        u_misfire, u_hang, u_delay, u_cato = self._rng.random(4)
        z_speed, z_pitch, z_yaw = self._rng.standard_normal(3)
        u_stuck, u_short, u_azimuth = self._rng.random(3)   # drawn after the others: their draws stay put
        stuck_s = p.get("SIM_LNCH_STUCK_S") if u_stuck < p.get("SIM_LNCH_STUCK") else None
        burn_fraction = p.get("SIM_LNCH_SHORT_F") if u_short < p.get("SIM_LNCH_SHORT") else 1.0
        misalign = (math.radians(p.get("SIM_LNCH_MISAL")), 2.0 * math.pi * float(u_azimuth))
        error = LaunchError(1.0 + 0.01 * p.get("SIM_LNCH_VSD") * float(z_speed),
                            math.radians(p.get("SIM_LNCH_PNT")) * float(z_pitch),
                            math.radians(p.get("SIM_LNCH_PNT")) * float(z_yaw))
        if error.speed_factor <= 0.05:
            error = LaunchError(0.05, error.pitch_rad, error.yaw_rad)   # a scatter of tens of % still flies
        if u_misfire < p.get("SIM_LNCH_MISF"):
            return FaultDraw("misfire", 0.0, error)
        if u_cato < p.get("SIM_LNCH_CATO"):
            return FaultDraw("cato", 0.0, error)
        if u_hang < p.get("SIM_LNCH_HANG"):
            return FaultDraw("hang_fire", max(1e-3, float(1.0 - u_delay) * p.get("SIM_LNCH_HANG_S")), error,
                             stuck_s, burn_fraction, *misalign)
        return FaultDraw("ok", 0.0, error, stuck_s, burn_fraction, *misalign)
