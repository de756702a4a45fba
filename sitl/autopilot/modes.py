"""Flight modes with ArduCopter's numbers, and the RTL and landing sequences.

Each mode turns the autopilot's situation into a :class:`NavTarget` every
control tick.  Modes that need a pilot's sticks (STABILIZE, ALT_HOLD, POSHOLD,
LOITER) read :class:`PilotInput`, which is neutral until MANUAL_CONTROL
arrives.  Numbers are ArduCopter's ``custom_mode`` values (pymavlink
``mode_mapping_acm``), so every ground station names them right.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from sitl.autopilot.control.position import ANGLE, POS, RATE, THRUST, VEL, NavTarget
from sitl.autopilot.nav import PathFollower
from sitl.autopilot.params import ParamDef
from sitl.core.frames import Vec3

if TYPE_CHECKING:
    from sitl.autopilot.autopilot import Autopilot


class ModeId(enum.IntEnum):
    """ArduCopter flight-mode numbers."""

    STABILIZE = 0
    ALT_HOLD = 2
    AUTO = 3
    GUIDED = 4
    LOITER = 5
    RTL = 6
    LAND = 9
    POSHOLD = 16
    BRAKE = 17


#: Modes that may be armed in (ArduCopter refuses AUTO, RTL and LAND).
ARMABLE = {ModeId.STABILIZE, ModeId.ALT_HOLD, ModeId.GUIDED, ModeId.LOITER, ModeId.POSHOLD, ModeId.BRAKE}

PARAMS = (
    ParamDef("RTL_ALT", 1500, 200, 300000, "cm", "RTL climbs to at least this height above home"),
    ParamDef("RTL_ALT_FINAL", 0, 0, 100000, "cm", "RTL's final height above home (0: land)"),
    ParamDef("RTL_LOIT_TIME", 5000, 0, 60000, "ms", "RTL hovers this long above home before descending"),
    ParamDef("RTL_SPEED", 0, 0, 2000, "cm/s", "RTL's return speed (0: WPNAV_SPEED)"),
    ParamDef("LAND_SPEED", 50, 30, 200, "cm/s", "Final descent speed of a landing"),
    ParamDef("LAND_SPEED_HIGH", 0, 0, 500, "cm/s", "Descent speed above LAND_ALT_LOW (0: WPNAV_SPEED_DN)"),
    ParamDef("LAND_ALT_LOW", 1000, 100, 10000, "cm", "Height below which a landing slows to LAND_SPEED"),
    ParamDef("LOIT_SPEED", 1250, 20, 3500, "cm/s", "Horizontal speed at full stick in LOITER and POSHOLD"),
    ParamDef("PILOT_SPEED_UP", 250, 50, 500, "cm/s", "Climb rate at full throttle stick in ALT_HOLD, LOITER"),
    ParamDef("PILOT_SPEED_DN", 0, 0, 500, "cm/s", "Descent rate at zero throttle stick (0: PILOT_SPEED_UP)"),
    ParamDef("PILOT_TKOFF_ALT", 0, 0, 1000, "cm", "Pilot takeoff height (read by QGC's takeoff button)"),
    ParamDef("PILOT_Y_RATE", 90, 10, 360, "deg/s", "Yaw rate at full yaw stick"),
)

#: Throttle-stick dead band around the middle (fraction of full travel).
THROTTLE_DEADZONE = 0.1


@dataclass
class PilotInput:
    """Sticks, normalised: roll, pitch, yaw in -1..1, throttle 0..1 (0.5 = middle)."""

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    throttle: float = 0.5

    def climb_fraction(self) -> float:
        """Throttle stick as -1..1 climb demand with a dead band in the middle."""
        t = self.throttle - 0.5
        if abs(t) < THROTTLE_DEADZONE / 2:
            return 0.0
        return (t - math.copysign(THROTTLE_DEADZONE / 2, t)) / (0.5 - THROTTLE_DEADZONE / 2)


class FlightMode:
    """A mode: ``enter`` may refuse (returns a reason), ``update`` gives the target."""

    mode_id: ModeId

    def enter(self, ap: "Autopilot") -> str | None:
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        raise NotImplementedError


def _pilot_yaw(ap: "Autopilot", dt_s: float) -> float:
    """Integrate the yaw stick into the heading target."""
    rate = ap.pilot.yaw * math.radians(ap.params.get("PILOT_Y_RATE"))
    ap.yaw_target += rate * dt_s
    return rate


def _pilot_climb_rate(ap: "Autopilot") -> float:
    """Down velocity (m/s) from the throttle stick."""
    c = ap.pilot.climb_fraction()
    up = ap.params.get("PILOT_SPEED_UP") / 100.0
    dn = (ap.params.get("PILOT_SPEED_DN") or ap.params.get("PILOT_SPEED_UP")) / 100.0
    return -c * up if c > 0 else -c * dn


class Stabilize(FlightMode):
    """Sticks are lean angles and throttle; nothing holds position or height."""

    mode_id = ModeId.STABILIZE

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        amax = ap.attitude.angle_max_rad
        rate = _pilot_yaw(ap, dt_s)
        # Middle stick is hover thrust, full stick twice hover (ArduPilot's curve, linearised).
        frac = 2.0 * min(max(ap.pilot.throttle, 0.0), 1.0)
        return NavTarget(ANGLE, THRUST, roll_pitch_rad=(ap.pilot.roll * amax, ap.pilot.pitch * amax),
                         thrust_fraction=frac, yaw_rad=ap.yaw_target, yaw_rate_radps=rate)


class AltHold(FlightMode):
    """Sticks are lean angles; the throttle stick is a climb rate, neutral holds height."""

    mode_id = ModeId.ALT_HOLD

    def enter(self, ap: "Autopilot") -> str | None:
        self.hold_down = ap.position()[2]
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        amax = ap.attitude.angle_max_rad
        rate = _pilot_yaw(ap, dt_s)
        vd = _pilot_climb_rate(ap)
        if ap.recovery_point is not None:
            self.hold_down = ap.recovery_point[2]
        if vd != 0.0:
            self.hold_down = ap.position()[2]
            vertical = RATE
        else:
            vertical = POS
        return NavTarget(ANGLE, vertical, pos_ned=(0.0, 0.0, self.hold_down), vel_ned=(0.0, 0.0, vd),
                         roll_pitch_rad=(ap.pilot.roll * amax, ap.pilot.pitch * amax),
                         yaw_rad=ap.yaw_target, yaw_rate_radps=rate)


class Loiter(FlightMode):
    """Holds a point; sticks move it at up to LOIT_SPEED.  POSHOLD behaves the same here."""

    mode_id = ModeId.LOITER

    def enter(self, ap: "Autopilot") -> str | None:
        self.hold = ap.stopping_point()
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        rate = _pilot_yaw(ap, dt_s)
        if ap.recovery_point is not None:
            self.hold = ap.recovery_point
        speed = ap.params.get("LOIT_SPEED") / 100.0
        # Sticks in the body frame: pitch forward is -1 (ArduPilot's convention), roll right +1.
        fwd, right = -ap.pilot.pitch * speed, ap.pilot.roll * speed
        c, s = math.cos(ap.yaw_target), math.sin(ap.yaw_target)
        vn, ve = fwd * c - right * s, fwd * s + right * c
        vd = _pilot_climb_rate(ap)
        n, e, d = self.hold
        if vn or ve:
            n, e = ap.position()[0], ap.position()[1]
        if vd:
            d = ap.position()[2]
        self.hold = (n + vn * dt_s, e + ve * dt_s, d + vd * dt_s)
        return NavTarget(POS, POS, self.hold, (vn, ve, vd), yaw_rad=ap.yaw_target, yaw_rate_radps=rate)


class PosHold(Loiter):
    mode_id = ModeId.POSHOLD


class Brake(FlightMode):
    """Stops as hard as the lean limit allows, then holds where it stopped."""

    mode_id = ModeId.BRAKE

    def enter(self, ap: "Autopilot") -> str | None:
        self.hold: Vec3 | None = None
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        if ap.recovery_point is not None:
            self.hold = ap.recovery_point
        if self.hold is None:
            v = ap.velocity()
            if math.sqrt(sum(c * c for c in v)) > 0.2:
                return NavTarget(VEL, VEL, vel_ned=(0.0, 0.0, 0.0), yaw_rad=ap.yaw_target)
            self.hold = ap.position()
        return NavTarget(POS, POS, self.hold, yaw_rad=ap.yaw_target)


class Guided(FlightMode):
    """Goes where it is told: takeoff, a position (straight line), or a velocity."""

    mode_id = ModeId.GUIDED
    VELOCITY_TIMEOUT_S = 3.0

    def enter(self, ap: "Autopilot") -> str | None:
        self.path: PathFollower | None = None
        self.hold = ap.stopping_point()
        self.velocity: Vec3 | None = None
        self.velocity_until_us = 0
        return None

    def goto(self, ap: "Autopilot", target: Vec3, speed_mps: float | None = None) -> None:
        """Fly a straight line to ``target`` (NED) and hold there."""
        self.velocity = None
        self.path = ap.path_to(target, speed_mps)
        self.hold = target

    def set_velocity(self, ap: "Autopilot", vel_ned: Vec3) -> None:
        """Fly at ``vel_ned`` until the next setpoint or for 3 s (then stop)."""
        self.path = None
        self.velocity = vel_ned
        self.velocity_until_us = ap.now_us + int(self.VELOCITY_TIMEOUT_S * 1e6)

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        if ap.recovery_point is not None:
            if self.hold != ap.recovery_point:
                self.goto(ap, ap.recovery_point)
        if self.velocity is not None:
            if ap.now_us < self.velocity_until_us:
                pos = ap.position()
                return NavTarget(VEL, VEL, pos, self.velocity, yaw_rad=ap.yaw_target)
            self.velocity = None
            self.hold = ap.stopping_point()
        if self.path is not None:
            pos, vel = self.path.update(dt_s, ap.position())
            return NavTarget(POS, POS, pos, vel, yaw_rad=ap.yaw_target)
        return NavTarget(POS, POS, self.hold, yaw_rad=ap.yaw_target)


class Auto(FlightMode):
    """Flies the mission."""

    mode_id = ModeId.AUTO

    def enter(self, ap: "Autopilot") -> str | None:
        if not ap.mission.items or ap.mission.first_index() >= len(ap.mission.items):
            return "no mission loaded"
        if ap.mission.finished:
            ap.mission.reset()
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        return ap.mission.update(ap, dt_s)


class Lander:
    """Descends over a point and lands: fast above LAND_ALT_LOW, LAND_SPEED below."""

    def start(self, ap: "Autopilot", point: Vec3 | None = None) -> None:
        p = point or ap.stopping_point()
        self.point = (p[0], p[1])
        self.finished = False
        ap.status("Landing", 6)

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        if ap.landed:
            if not self.finished:
                self.finished = True
                ap.on_landed_after_landing()
            return NavTarget(POS, RATE, (self.point[0], self.point[1], 0.0), (0.0, 0.0, 0.0),
                             yaw_rad=ap.yaw_target)
        alt = -ap.position()[2]
        low = ap.params.get("LAND_ALT_LOW") / 100.0
        fast = (ap.params.get("LAND_SPEED_HIGH") or ap.params.get("WPNAV_SPEED_DN")) / 100.0
        slow = ap.params.get("LAND_SPEED") / 100.0
        # Blend the descent rate down to LAND_SPEED over the last metres above LAND_ALT_LOW.
        rate = slow if alt <= low else min(fast, slow + (alt - low) * 0.5)
        return NavTarget(POS, RATE, (self.point[0], self.point[1], ap.position()[2]), (0.0, 0.0, rate),
                         yaw_rad=ap.yaw_target, speed_dn_mps=max(fast, slow))


class Land(FlightMode):
    """Lands where it is."""

    mode_id = ModeId.LAND

    def enter(self, ap: "Autopilot") -> str | None:
        ap.lander.start(ap)
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        return ap.lander.update(ap, dt_s)


class ReturnToLaunch:
    """Climb to RTL_ALT, fly home, hover RTL_LOIT_TIME, descend, land (the RTL sequence)."""

    def start(self, ap: "Autopilot") -> None:
        self.finished = False
        pos = ap.position()
        rtl_alt = ap.params.get("RTL_ALT") / 100.0
        self.home = ap.home_ned
        self.cruise_down = min(pos[2], self.home[2] - rtl_alt)
        self.phase = "climb"
        self.path = ap.path_to((pos[0], pos[1], self.cruise_down))
        ap.status("RTL: returning home", 6)

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        if self.phase == "climb" and self.path.done and abs(ap.position()[2] - self.cruise_down) < 1.0:
            speed = ap.params.get("RTL_SPEED") / 100.0 or None
            self.path = ap.path_to((self.home[0], self.home[1], self.cruise_down), speed)
            self.phase = "return"
        elif self.phase == "return" and self.path.done and \
                ap.distance_to((self.home[0], self.home[1], self.cruise_down)) < 1.0:
            self.phase = "loiter"
            self.loiter_until_us = ap.now_us + int(ap.params.get("RTL_LOIT_TIME") * 1000)
        elif self.phase == "loiter" and ap.now_us >= self.loiter_until_us:
            final = ap.params.get("RTL_ALT_FINAL") / 100.0
            if final > 0.0:
                self.path = ap.path_to((self.home[0], self.home[1], self.home[2] - final))
                self.phase = "final"
            else:
                ap.lander.start(ap, (self.home[0], self.home[1], self.cruise_down))
                self.phase = "land"
        if self.phase == "land":
            t = ap.lander.update(ap, dt_s)
            self.finished = ap.lander.finished
            return t
        pos, vel = self.path.update(dt_s, ap.position())
        return NavTarget(POS, POS, pos, vel, yaw_rad=ap.yaw_target)


class Rtl(FlightMode):
    """Return to launch."""

    mode_id = ModeId.RTL

    def enter(self, ap: "Autopilot") -> str | None:
        if ap.landed:
            return "landed"
        ap.rtl.start(ap)
        return None

    def update(self, ap: "Autopilot", dt_s: float) -> NavTarget:
        return ap.rtl.update(ap, dt_s)


MODE_CLASSES: dict[ModeId, type[FlightMode]] = {
    m.mode_id: m for m in (Stabilize, AltHold, Auto, Guided, Loiter, Rtl, Land, PosHold, Brake)
}
