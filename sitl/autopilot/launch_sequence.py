"""Launch sequencing: the autopilot's interlocks, the open-loop window, recovery.

A launch request passes the autopilot's interlocks here (armed, airborne, at or
above ``LNCH_MIN_ALT``, a mode that allows it, no launch still in progress);
the physical checks and the separation itself are the simulation's
(:mod:`sitl.physics.launch_physics`).  After separation the sequence is:

``OPEN_LOOP``
    the ``thesis`` model holds the motors for its window: the controllers are
    reset and do nothing;
``RECOVERING``
    the active mode is given the pre-launch point (position, altitude) as its
    target: it stops the drift, flies back and holds;
``DONE``
    recovered (the criterion below), or the vehicle reached the ground.

Recovery criterion: within ``RECOVERY_RADIUS_M`` horizontally and
``RECOVERY_ALT_M`` vertically of the pre-launch point, slower than
``RECOVERY_SPEED_MPS``, tilted no more than ``RECOVERY_TILT_DEG`` beyond its tilt
before the launch (in wind the vehicle hovers leaning into it), for
``RECOVERY_HOLD_S`` without a break.
"""

from __future__ import annotations

import enum
import math
from typing import Any

from sitl.autopilot.modes import LAUNCH_MODES, ModeId
from sitl.core.frames import Quat, Vec3
from sitl.core.params import INT8, ParamDef
from sitl.core.wire import unset
from sitl.physics import recoil
from sitl.physics.launch_physics import Refusal

PARAMS = (
    ParamDef("LNCH_MIN_ALT", 10.0, 0.0, 1000.0, "m", "Lowest height above home a launch is allowed at"),
    ParamDef("LNCH_TIMEOUT", 2.0, 0.1, 60.0, "s", "The rocket must leave this long after ignition, or LNCH_FAIL_ACT"),
    ParamDef("LNCH_FAIL_ACT", 0, 0, 3, "", "After a launch that failed (no departure, stuck) or a mission's "
             "refused launch: 0 carry on, 1 hold (LOITER), 2 RTL, 3 LAND", ptype=INT8),
)

#: LNCH_FAIL_ACT's values: the mode each one switches to (0: none, the mission goes on).
FAIL_ACTIONS: dict[int, ModeId | None] = {0: None, 1: ModeId.LOITER, 2: ModeId.RTL, 3: ModeId.LAND}

RECOVERY_RADIUS_M = 1.0
RECOVERY_ALT_M = 0.5
RECOVERY_SPEED_MPS = 0.5
RECOVERY_TILT_DEG = 5.0
RECOVERY_HOLD_S = 1.0
#: A push along the launcher's axis this much (m/s², specific force) above what the accelerometer read
#: at ignition, with the rocket not gone: its motor burns in the tube (a 1 kg rocket's J motor gives
#: about 70 m/s² on this vehicle; the vehicle's own manoeuvres stay well below).
STUCK_PUSH_MPS2 = 10.0


def tilt_deg(q: Quat) -> float:
    """Angle between the body's z axis and the vertical (degrees)."""
    w, x, y, z = q
    c = 1.0 - 2.0 * (x * x + y * y)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def within_recovery(pos: Vec3, vel: Vec3, q: Quat, point: Vec3, tilt0_deg: float = 0.0) -> bool:
    """The instantaneous part of the recovery criterion (``tilt0_deg``: the tilt before the launch,
    which the allowed tilt adds to)."""
    # Written out, as sitl/runtime/_quiet.c has it (math.hypot's algorithm differs between versions).
    a, b = pos[0] - point[0], pos[1] - point[1]
    dh = math.sqrt(a * a + b * b)
    dv = abs(pos[2] - point[2])
    speed = math.sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2])
    return (dh <= RECOVERY_RADIUS_M and dv <= RECOVERY_ALT_M and speed <= RECOVERY_SPEED_MPS
            and tilt_deg(q) <= RECOVERY_TILT_DEG + max(tilt0_deg, 0.0))


class LaunchPhase(enum.Enum):
    """Where the current launch is (see the module docstring)."""

    IDLE = "idle"
    OPEN_LOOP = "open loop"
    RECOVERING = "recovering"
    DONE = "done"


class LaunchSequencer:
    """The state of the current launch, if any."""

    def __init__(self) -> None:
        self.phase = LaunchPhase.IDLE
        self.point: Vec3 | None = None
        self.tilt0_deg = 0.0
        self.t_launch_us = 0
        self.open_loop_end_us = 0
        #: when the vehicle last came within the recovery bounds (µs; None: outside them)
        self.inside_since_us: int | None = None
        self.recovery_time_s: float | None = None
        #: the igniter fired at this time (µs) and the launcher has not yet reported the rocket gone
        #: (None: no ignition pending)
        self.ignition_us: int | None = None
        #: the accelerometer's reading at ignition (m/s², FRD; None: no reading)
        self.ignition_accel_frd: Vec3 | None = None

    @property
    def awaiting_departure(self) -> bool:
        """Ignition commanded, the rocket still in the launcher (a misfire or a hang-fire, so far)."""
        return self.ignition_us is not None

    def ignite(self, t_us: int, accel_frd_mps2: Vec3 | None = None) -> None:
        """The igniter fired at ``t_us`` (the accelerometer reading ``accel_frd_mps2`` then): the rocket
        should leave now (:meth:`begin` says it did)."""
        self.ignition_us = t_us
        self.ignition_accel_frd = accel_frd_mps2

    def stuck_push(self, accel_frd_mps2: Vec3, axis_frd: Vec3) -> bool:
        """True once if, the rocket not gone, the accelerometer feels a push along the launcher's axis
        (:data:`STUCK_PUSH_MPS2` above the reading at ignition): the rocket is stuck, its motor burning.
        The ignition is then no longer awaited."""
        f0 = self.ignition_accel_frd
        if self.ignition_us is None or f0 is None:
            return False
        push = sum((accel_frd_mps2[i] - f0[i]) * axis_frd[i] for i in range(3))
        if push < STUCK_PUSH_MPS2:
            return False
        self.ignition_us = None
        return True

    def departure_overdue(self, t_us: int, timeout_s: float) -> bool:
        """True once, ``timeout_s`` after an ignition the rocket did not follow (then no longer awaited)."""
        if self.ignition_us is None or (t_us - self.ignition_us) * 1e-6 < timeout_s:
            return False
        self.ignition_us = None
        return True

    def interlocks(self, armed: bool, landed: bool, altitude_m: float, min_alt_m: float,
                   mode: ModeId) -> Refusal | None:
        """The autopilot's reasons to refuse a launch now (None: go ahead)."""
        if not armed:
            return Refusal("disarmed", "vehicle is disarmed", True)
        if landed:
            return Refusal("on_ground", "vehicle is on the ground", True)
        if self.phase in (LaunchPhase.OPEN_LOOP, LaunchPhase.RECOVERING):
            return Refusal("busy", "a launch is still in progress (recovering)", True)
        if self.ignition_us is not None:
            return Refusal("busy", "ignition in progress: waiting for the rocket to leave", True)
        if mode not in LAUNCH_MODES:
            allowed = ", ".join(m.name for m in sorted(LAUNCH_MODES))
            return Refusal("mode", f"launch not allowed in {mode.name} (allowed: {allowed})", True)
        if altitude_m < min_alt_m:
            return Refusal("below_min_alt", f"altitude {altitude_m:.2f} m is below LNCH_MIN_ALT "
                                            f"{min_alt_m:g} m", True)
        return None

    def begin(self, t_us: int, point: Vec3, open_loop_us: int, tilt0_deg: float = 0.0) -> None:
        """The rocket has left at ``t_us``; ``point`` is where to return to, ``tilt0_deg`` the tilt before."""
        self.ignition_us = None
        self.t_launch_us = t_us
        self.point = point
        self.tilt0_deg = tilt0_deg
        self.open_loop_end_us = t_us + open_loop_us
        self.phase = LaunchPhase.OPEN_LOOP if open_loop_us > 0 else LaunchPhase.RECOVERING
        self.inside_since_us = None
        self.recovery_time_s = None

    @property
    def active(self) -> bool:
        """True between a launch and the end of its recovery."""
        return self.phase in (LaunchPhase.OPEN_LOOP, LaunchPhase.RECOVERING)

    def update(self, t_us: int, pos: Vec3, vel: Vec3, q: Quat, landed: bool) -> bool:
        """Advance the phases; True on the tick the vehicle is declared recovered."""
        if self.phase is LaunchPhase.OPEN_LOOP and t_us >= self.open_loop_end_us:
            self.phase = LaunchPhase.RECOVERING
        if self.phase is not LaunchPhase.RECOVERING or self.point is None:
            return False
        if landed:
            self.phase = LaunchPhase.DONE
            return False
        if not within_recovery(pos, vel, q, self.point, self.tilt0_deg):
            self.inside_since_us = None
            return False
        if self.inside_since_us is None:
            self.inside_since_us = t_us
        if (t_us - self.inside_since_us) * 1e-6 >= RECOVERY_HOLD_S:
            self.recovery_time_s = (self.inside_since_us - self.t_launch_us) * 1e-6
            self.phase = LaunchPhase.DONE
            return True
        return False

    def reset(self) -> None:
        """Forget any launch (scenario reset)."""
        LaunchSequencer.__init__(self)


def launch_overrides(model_code: float, recoil_fraction: float, pulse_s: float,
                     window_s: float) -> dict[str, Any]:
    """Launch-command parameters 2-5 → per-launch overrides (0 or NaN: the vehicle's default).

    ``model_code`` is a recoil model's code (:data:`sitl.physics.recoil.MODELS`);
    an unknown code becomes a name the launch then refuses with a reason.
    ``pulse_s`` < 0 asks for an impulse.
    """
    out: dict[str, Any] = {}
    if not unset(model_code):
        model = recoil.by_code(int(model_code)) if math.isfinite(model_code) and model_code == int(model_code) \
            else None
        out["model"] = model.name if model is not None else f"code {model_code:g}"
    if not unset(recoil_fraction):
        out["recoil_fraction"] = recoil_fraction
    if not unset(pulse_s):
        out["pulse_duration_s"] = 0.0 if pulse_s < 0 else pulse_s
    if not unset(window_s):
        out["thesis_window_s"] = window_s
    return out
