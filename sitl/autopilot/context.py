"""What a flight mode or the mission executor sees each tick, and what it may ask for.

Modes and the mission executor never hold the :class:`~sitl.autopilot.autopilot.Autopilot`.
They get a :class:`FlightContext`, refreshed by the autopilot before each call:

* to read: the time, the vehicle's navigation state (position, velocity,
  attitude, landed), home, the geodetic frame, the parameters, the pilot's
  sticks, the heading target, the navigation speed and limits, the point to
  recover to after a launch, whether a launch is under way, and the mission
  (for AUTO);
* to return: a :class:`~sitl.autopilot.control.position.NavTarget` (their
  result), and requests the autopilot carries out after the call: events
  for the link (status texts, mission progress), take off, disarm, launch, a
  new navigation speed.

So a mode can be tested with a context built by hand, and nothing in
``modes/`` or ``mission/`` imports the autopilot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol

from sitl.autopilot.control.position import POS, NavLimits, NavTarget
from sitl.autopilot.events import Severity, StatusText
from sitl.autopilot.nav import PathFollower, stopping_point
from sitl.core.frames import Quat, Vec3
from sitl.core.geo import LocalFrame


class ParamReader(Protocol):
    """Read access to parameters (modes never write them)."""

    def get(self, name: str) -> float: ...

    def get_int(self, name: str) -> int: ...

    def get_si(self, name: str) -> float: ...


class MissionRunner(Protocol):
    """What AUTO needs of the mission executor (see :mod:`sitl.autopilot.mission.executor`)."""

    finished: bool

    @property
    def landing(self) -> bool: ...

    @property
    def destination(self) -> Vec3 | None: ...

    def ready(self) -> bool: ...

    def reset(self) -> None: ...

    def update(self, ctx: "FlightContext", dt_s: float) -> NavTarget: ...

    def on_landed(self, ctx: "FlightContext") -> None: ...

    def set_speed(self, speed_mps: float) -> None: ...


@dataclass(slots=True)
class PilotInput:
    """Sticks, normalised: roll, pitch, yaw in -1..1, throttle 0..1 (0.5 = middle)."""

    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0
    throttle: float = 0.5


@dataclass(frozen=True, slots=True)
class LaunchRequest:
    """A launch a mission item asks for: velocity (m/s) and per-launch recoil overrides."""

    rocket_speed_mps: float
    overrides: dict[str, Any]
    seq: int


@dataclass(slots=True)
class Requests:
    """What a mode or the executor asked for during one call (carried out afterwards).

    ``actions`` are the mission's DO items that act on the vehicle's outputs or
    heading, as (name, arguments) pairs for the commander: ``("condition_yaw",
    (angle_deg, rate_dps, direction, relative))``, ``("set_roi", (point_ned_m or None,))``,
    ``("set_servo", (channel, pwm_us))``, ``("set_relay", (relay, on))``.
    """

    events: list[Any] = field(default_factory=list)
    takeoff: bool = False
    disarm_reason: str | None = None
    launch: LaunchRequest | None = None
    nav_speed_mps: float | None = None
    actions: list[tuple[str, tuple]] = field(default_factory=list)


class FlightContext:
    """The read-only view of the vehicle a mode flies by, and its request outbox."""

    __slots__ = ("now_us", "pos_ned_m", "vel_ned_mps", "q_wxyz", "landed", "home_ned_m", "local",
                 "params", "pilot", "yaw_target_rad", "nav_speed_mps", "recovery_point_ned_m",
                 "limits", "angle_max_rad", "launch_busy", "mission", "rally_points_ned_m", "requests")

    def __init__(self, params: ParamReader, local: LocalFrame, mission: MissionRunner,
                 limits: NavLimits, angle_max_rad: float) -> None:
        self.params = params
        self.local = local
        self.mission = mission
        self.limits = limits
        self.angle_max_rad = angle_max_rad
        self.now_us = 0
        self.pos_ned_m: Vec3 = (0.0, 0.0, 0.0)
        self.vel_ned_mps: Vec3 = (0.0, 0.0, 0.0)
        self.q_wxyz: Quat = (1.0, 0.0, 0.0, 0.0)
        self.landed = True
        self.home_ned_m: Vec3 = (0.0, 0.0, 0.0)
        self.pilot = PilotInput()
        self.yaw_target_rad = 0.0
        self.nav_speed_mps: float | None = None
        self.recovery_point_ned_m: Vec3 | None = None
        #: a launch is pending or its open-loop window / recovery is under way
        self.launch_busy = False
        #: the rally points RTL may return to (NED, m; their altitude above home)
        self.rally_points_ned_m: list[Vec3] = []
        self.requests = Requests()


    def altitude_above_home_m(self) -> float:
        """Height above home (m)."""
        return -(self.pos_ned_m[2] - self.home_ned_m[2])

    def distance_to(self, p: Vec3) -> float:
        """Straight-line distance from the vehicle to ``p`` (NED, m)."""
        q = self.pos_ned_m
        return math.sqrt((q[0] - p[0]) ** 2 + (q[1] - p[1]) ** 2 + (q[2] - p[2]) ** 2)

    def stopping_point(self) -> Vec3:
        """Where the vehicle would stop braking at the navigation accelerations."""
        if self.landed:
            return self.pos_ned_m
        lim = self.limits
        return stopping_point(self.pos_ned_m, self.vel_ned_mps, lim.accel_h_mps2, lim.accel_z_mps2)

    def hold_point(self) -> Vec3:
        """The point a holding mode keeps (the recovery point after a launch)."""
        return self.recovery_point_ned_m if self.recovery_point_ned_m is not None else self.stopping_point()

    def hold_target(self) -> NavTarget:
        """Hold :meth:`hold_point` at the current heading target."""
        return NavTarget(POS, POS, self.hold_point(), yaw_rad=self.yaw_target_rad)

    def path_to(self, target: Vec3, speed_mps: float | None = None) -> PathFollower:
        """A straight-line path from the vehicle to ``target`` (NED, m)."""
        lim = self.limits
        speed = speed_mps or self.nav_speed_mps or lim.speed_h_mps
        return PathFollower(self.pos_ned_m, target, speed, lim.speed_up_mps, lim.speed_dn_mps,
                            lim.accel_h_mps2, lim.accel_z_mps2)


    def status(self, text: str, severity: Severity = Severity.INFO) -> None:
        """A message for people (STATUSTEXT)."""
        self.requests.events.append(StatusText(int(severity), text))

    def emit(self, event: Any) -> None:
        """An event for the link (mission progress)."""
        self.requests.events.append(event)

    def request_takeoff(self) -> None:
        """The vehicle may leave the ground now."""
        self.requests.takeoff = True

    def request_disarm(self, reason: str) -> None:
        """A deliberate landing touched down: disarm, saying ``reason``."""
        self.requests.disarm_reason = reason

    def request_launch(self, request: LaunchRequest) -> None:
        """Ask the simulation to launch (a mission's launch item)."""
        self.requests.launch = request
        self.launch_busy = True

    def act(self, name: str, *args: Any) -> None:
        """A mission DO item for the commander (see :class:`Requests`)."""
        self.requests.actions.append((name, args))

    def set_nav_speed(self, speed_mps: float) -> None:
        """A new horizontal navigation speed, for paths planned from now on."""
        self.nav_speed_mps = speed_mps
        self.requests.nav_speed_mps = speed_mps

    def take_requests(self) -> Requests | None:
        """The requests made since the last call (None: there were none), and a fresh outbox."""
        r = self.requests
        if not (r.events or r.takeoff or r.disarm_reason is not None or r.launch is not None
                or r.nav_speed_mps is not None or r.actions):
            return None
        self.requests = Requests()
        return r
