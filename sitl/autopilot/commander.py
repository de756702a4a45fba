"""The autopilot's command entry points: what a ground station, a script or a test asks.

Each returns an :class:`~sitl.autopilot.outcome.Outcome` (a result the link maps
onto MAV_RESULT, and a reason for people).  :class:`Commander` is the half of
:class:`~sitl.autopilot.autopilot.Autopilot` that handles requests from
outside, as ArduCopter keeps its ``Copter`` class in one file per job; the
state it works on (declared below) is the autopilot's.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

from sitl.autopilot.context import FlightContext
from sitl.autopilot.events import MissionCurrent, Severity
from sitl.autopilot.mission.items import MissionItem
from sitl.autopilot.modes import ARMABLE, FlightMode, ModeId
from sitl.autopilot.modes.guided import Guided
from sitl.autopilot.outcome import ACCEPTED, Outcome, Result, denied, rejected
from sitl.autopilot.rally import rally_points_ned
from sitl.core.frames import Vec3, euler_from_quat

if TYPE_CHECKING:
    from sitl.autopilot.control.cascade import ControlCascade
    from sitl.autopilot.events import EventQueue
    from sitl.autopilot.failsafe import FailsafeAction, Failsafes
    from sitl.autopilot.fence import Fence
    from sitl.autopilot.mission.executor import MissionExecutor
    from sitl.autopilot.outputs import Outputs
    from sitl.autopilot.rc_input import RcInput
    from sitl.autopilot.yaw import YawControl
    from sitl.core.geo import LocalFrame
    from sitl.core.params import ParamStore
    from sitl.physics.battery import BatteryState
    from sitl.physics.model import VehicleState

#: The highest takeoff or GUIDED target the autopilot accepts (m above home); targets below
#: home's level would be underground (the ground is flat here).
MAX_TAKEOFF_ALT_M = 1000.0
#: The farthest GUIDED target from home (m), as far as home may be moved from the origin.
MAX_GOTO_DISTANCE_M = 50_000.0
#: DO_CHANGE_SPEED's accepted range (m/s).
MAX_NAV_SPEED_MPS = 20.0


class Commander:
    """Command entry points (see the module docstring)."""

    # The autopilot's state these methods use (set by Autopilot.__init__ and reset).
    state: "VehicleState"
    battery: "BatteryState"
    params: "ParamStore"
    events: "EventQueue"
    mission: "MissionExecutor"
    failsafes: "Failsafes"
    cascade: "ControlCascade"
    mode: FlightMode
    _modes: dict[ModeId, FlightMode]
    armed: bool
    home_ned: Vec3
    yaw_target: float
    nav_speed_mps: float | None
    rc: "RcInput"
    outputs: "Outputs"
    yaw: "YawControl"
    fence: "Fence"
    local: "LocalFrame"
    rally_items: list[MissionItem]
    ctx: FlightContext
    now_us: int
    _liftoff: bool
    _idle_since_us: int | None

    # Provided by Autopilot (properties there):
    @property
    def landed(self) -> bool:
        raise NotImplementedError

    @property
    def mode_id(self) -> ModeId:
        raise NotImplementedError

    _call_mode: Callable
    _disarm: Callable[[str], None]
    _apply_failsafe: Callable[["FailsafeAction | None"], None]
    position: Callable[[], Vec3]
    status: Callable[..., None]


    def arm(self, force: bool = False) -> Outcome:
        """Arm the motors (ArduCopter's checks unless ``force``)."""
        if self.armed:
            return ACCEPTED
        if not force and self.params.get_int("ARMING_CHECK") != 0:
            problem = self._prearm_problem()
            if problem:
                # ArduCopter's wording: "Arm: ..." for what the arming itself checks, "PreArm: ..." for
                # the pre-arm checks; both at CRITICAL.
                text = problem if problem.startswith(("Arm: ", "PreArm: ")) else f"PreArm: {problem}"
                self.status(text, Severity.CRITICAL)
                return Outcome(Result.FAILED, text)
        self.armed = True
        self._idle_since_us = self.now_us
        self._liftoff = False
        self.cascade.reset()
        self.yaw_target = euler_from_quat(self.state.q_wxyz)[2]
        self._call_mode(lambda ctx: self.mode.enter(ctx))
        self.status("Arming motors")
        return ACCEPTED

    def _prearm_problem(self) -> str | None:
        arm_volt = self.params.get("BATT_ARM_VOLT")
        if not self.state.is_finite():
            return "state not finite"
        if not self.landed:
            return "vehicle is not on the ground"
        if self.mode_id not in ARMABLE:
            return f"Arm: {self.mode_id.name} mode not armable"
        if self.failsafes.battery.level > 0:
            return "battery failsafe"
        if 0 < arm_volt and 0 < self.battery.voltage_v < arm_volt:
            return "battery voltage below BATT_ARM_VOLT"
        if self.fence.enabled and self.fence.outside(self.state.pos_ned_m, self.home_ned):
            return "vehicle outside the fence"
        return None

    def disarm(self, force: bool = False) -> Outcome:
        """Stop the motors; refused in flight unless ``force``."""
        if not self.armed:
            return ACCEPTED
        if not self.landed and not force:
            return Outcome(Result.FAILED, "Disarm: vehicle is flying (force to override)")   # as ArduCopter
        self._disarm("Disarming motors")
        return ACCEPTED


    def set_mode(self, mode: int) -> Outcome:
        """Change flight mode (ArduCopter number)."""
        try:
            mid = ModeId(mode)
        except ValueError:
            return denied(f"Unknown mode {mode}")
        if mid is self.mode_id:
            return ACCEPTED
        new = self._modes.get(mid)
        if new is None:
            return denied(f"Mode {mid.name} is not supported by this vehicle")
        problem = self._call_mode(lambda ctx: new.enter(ctx))
        if problem and not self.armed and self.landed:
            # ArduCopter takes any of its modes on the ground while disarmed (AUTO with no mission, RTL)
            # and checks the mode when it arms ("PreArm: Mode requires mission", "Arm: ... not armable").
            problem = None
        if problem:
            self.status(f"Mode change to {mid.name} failed: {problem}", Severity.WARNING)
            return Outcome(Result.FAILED, f"Mode change to {mid.name} failed: {problem}")
        self.mode = new
        self.yaw.clear()  # CONDITION_YAW and the region of interest end with the mode, as in ArduCopter
        if mid is not ModeId.AUTO and self.mission.started:
            self.mission.restart_current()  # AUTO resumes the current item from where it is then
        return ACCEPTED

    def rc_override(self, channels_us: list[int], link_us: int) -> None:
        """RC_CHANNELS_OVERRIDE's channel values (link timeline, µs; see :mod:`.rc_input`)."""
        self.rc.override(channels_us, link_us)

    def manual_control(self, x: int, y: int, z: int, r: int, link_us: int) -> None:
        """MANUAL_CONTROL's axes (±1000; z 0..1000) as the pilot's sticks."""
        self.rc.manual_control(x, y, z, r, link_us)

    def check_rc(self, link_us: int) -> None:
        """Release RC overrides older than RC_OVERRIDE_TIME."""
        self.rc.expire(link_us)


    def _guided(self) -> Guided:
        g = self._modes[ModeId.GUIDED]
        assert isinstance(g, Guided)
        return g

    def takeoff(self, alt_m: float) -> Outcome:
        """GUIDED takeoff to ``alt_m`` above home."""
        if not (math.isfinite(alt_m) and 0.0 < alt_m <= MAX_TAKEOFF_ALT_M):
            return denied(f"takeoff altitude {alt_m} m is not in (0, {MAX_TAKEOFF_ALT_M:g}]")
        if self.mode_id is not ModeId.GUIDED:
            return Outcome(Result.FAILED, "Takeoff: needs GUIDED mode")   # ArduCopter: FAILED
        if not self.armed:
            return Outcome(Result.FAILED, "Takeoff: arm first")   # ArduCopter: FAILED
        guided = self._guided()
        pos = self.position()
        target = (pos[0], pos[1], self.home_ned[2] - alt_m)
        if not self.landed:
            if self._liftoff and guided.holding(target):
                return ACCEPTED  # the same takeoff, sent again
            return Outcome(Result.FAILED, "Takeoff: already flying")   # ArduCopter: FAILED
        self._liftoff = True
        self._call_mode(lambda ctx: guided.goto(ctx, target))
        self.status(f"Takeoff to {alt_m:.1f} m")
        return ACCEPTED

    def _guided_ready(self, what: str) -> Outcome | None:
        if self.mode_id is not ModeId.GUIDED:
            return rejected(f"{what} needs GUIDED mode")
        if not self.armed or self.landed:
            return rejected("not flying")
        return None

    def goto(self, target_ned: Vec3, speed_mps: float | None = None, yaw_rad: float | None = None) -> Outcome:
        """GUIDED: fly a straight line to ``target_ned`` and hold there."""
        if not all(math.isfinite(c) for c in target_ned):
            return denied("target is not finite")
        alt_m = self.home_ned[2] - target_ned[2]
        if not 0.0 <= alt_m <= MAX_TAKEOFF_ALT_M:
            return denied(f"target altitude {alt_m:.6g} m above home is outside 0..{MAX_TAKEOFF_ALT_M:g} m")
        dist_m = math.hypot(target_ned[0] - self.home_ned[0], target_ned[1] - self.home_ned[1])
        if dist_m > MAX_GOTO_DISTANCE_M:
            return denied(f"target is {dist_m / 1000:.0f} km from home (at most {MAX_GOTO_DISTANCE_M / 1000:g} km)")
        refusal = self._guided_ready("goto")
        if refusal is not None:
            return refusal
        if yaw_rad is not None and math.isfinite(yaw_rad):
            self.yaw_target = yaw_rad
        guided = self._guided()
        self._call_mode(lambda ctx: guided.goto(ctx, target_ned, speed_mps))
        return ACCEPTED

    def set_velocity(self, vel_ned_mps: Vec3, yaw_rad: float | None = None) -> Outcome:
        """GUIDED: fly at ``vel_ned_mps`` for up to 3 s (a setpoint stream keeps it going)."""
        if not all(math.isfinite(c) for c in vel_ned_mps):
            return denied("velocity is not finite")
        refusal = self._guided_ready("velocity setpoints")
        if refusal is not None:
            return refusal
        if yaw_rad is not None and math.isfinite(yaw_rad):
            self.yaw_target = yaw_rad
        guided = self._guided()
        self._call_mode(lambda ctx: guided.set_velocity(ctx, vel_ned_mps))
        return ACCEPTED

    def set_nav_speed(self, speed_mps: float) -> Outcome:
        """Horizontal navigation speed for GUIDED and AUTO (DO_CHANGE_SPEED)."""
        if not (math.isfinite(speed_mps) and 0.0 < speed_mps <= MAX_NAV_SPEED_MPS):
            return denied(f"speed {speed_mps} m/s is not in (0, {MAX_NAV_SPEED_MPS:g}]")
        self.nav_speed_mps = speed_mps
        self._call_mode(lambda ctx: self.mode.set_speed(ctx, speed_mps))
        return ACCEPTED

    def condition_yaw(self, angle_deg: float, rate_dps: float, direction: int, relative: bool) -> Outcome:
        """MAV_CMD_CONDITION_YAW: turn to a heading (GUIDED and AUTO steer by it)."""
        if not (math.isfinite(angle_deg) and 0.0 <= angle_deg <= 360.0 and math.isfinite(rate_dps)
                and rate_dps >= 0.0):
            return Outcome(Result.FAILED, f"CONDITION_YAW: angle {angle_deg} deg or rate {rate_dps} deg/s "
                                          "out of range")
        self.yaw.condition_yaw(angle_deg, rate_dps, direction, relative, self.yaw_target)
        return ACCEPTED

    def set_roi(self, point_ned: Vec3 | None) -> Outcome:
        """DO_SET_ROI_LOCATION (a point, NED from home) or DO_SET_ROI_NONE (None)."""
        if point_ned is not None and not all(math.isfinite(c) for c in point_ned):
            return denied("region of interest is not finite")
        self.yaw.set_roi(point_ned)
        return ACCEPTED

    def set_servo(self, channel: int, pwm_us: float) -> Outcome:
        """DO_SET_SERVO on an auxiliary output (5-16)."""
        return self.outputs.set_servo(channel, pwm_us)

    def set_relay(self, relay: int, on: bool) -> Outcome:
        """DO_SET_RELAY."""
        return self.outputs.set_relay(relay, on)

    def motor_test(self, motor: int, throttle_type: int, value: float, timeout_s: float, count: int) -> Outcome:
        """MAV_CMD_DO_MOTOR_TEST, on the ground and disarmed."""
        out = self.outputs.start_motor_test(motor, throttle_type, value, timeout_s, count, self.now_us,
                                            self.rc.pilot().throttle, self.armed, self.landed)
        if out.ok:
            self.status(f"Motor test: motor {motor} for {timeout_s:g} s")
        return out

    def fence_enable(self, enable: int) -> Outcome:
        """MAV_CMD_DO_FENCE_ENABLE: 0 off, 1 on (2, "floor off", leaves the other fences on)."""
        if enable not in (0, 1, 2):
            return denied(f"DO_FENCE_ENABLE: {enable} is not 0, 1 or 2")
        if enable == 2:
            self.params.set("FENCE_TYPE", self.params.get_int("FENCE_TYPE") & ~8)
        else:
            self.params.set("FENCE_ENABLE", enable)
        self.status("Fence enabled" if self.fence.enabled else "Fence disabled")
        return ACCEPTED

    def load_fence(self, items: list[MissionItem]) -> None:
        """New fence items (a completed upload)."""
        for problem in self.fence.load(items, self.local):
            self.status(f"Fence: {problem}, ignored", Severity.WARNING)

    def load_rally(self, items: list[MissionItem]) -> None:
        """New rally points (a completed upload)."""
        self.rally_items = list(items)
        self.ctx.rally_points_ned_m = rally_points_ned(items, self.local, self.home_ned)

    def set_home(self, home_ned: Vec3) -> Outcome:
        """Move home (RTL's destination and the reference of relative altitudes)."""
        if not all(math.isfinite(c) for c in home_ned):
            return denied("home is not finite")
        self.home_ned = home_ned
        return ACCEPTED


    def load_mission(self, items: list[MissionItem]) -> None:
        """Replace the mission (a completed upload)."""
        self.mission.load(items)
        if self.mode_id is ModeId.AUTO and not items:
            self.set_mode(ModeId.LOITER)

    def start_mission(self, first: int | None = None) -> Outcome:
        """MISSION_START: AUTO from ``first`` (or the start).  Disarmed, it is the change to AUTO
        (ArduCopter's answer, with a mission or without); armed with no mission, FAILED."""
        if not self.armed:
            return self.set_mode(ModeId.AUTO)
        if not self.mission.ready():
            return Outcome(Result.FAILED, "Mode change to AUTO failed: no mission loaded")
        self.mission.reset()
        if first is not None and first > 0 and not self.mission.set_current(first):
            return denied(f"no mission item {first}")
        if self.mode_id is not ModeId.AUTO:
            out = self.set_mode(ModeId.AUTO)
            if not out.ok:
                return out
        if self.landed:
            self._liftoff = True
        return ACCEPTED

    def set_mission_current(self, seq: int) -> Outcome:
        """MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT (no such item: DENIED, FAILED when armed, as ArduCopter)."""
        if not self.mission.set_current(seq):
            return Outcome(Result.FAILED if self.armed else Result.DENIED, f"no mission item {seq}")
        self.events.append(MissionCurrent(self.mission.current_seq))
        return ACCEPTED


    def on_gcs_heartbeat(self, link_us: int) -> None:
        """A ground station's heartbeat arrived (link timeline, µs)."""
        cleared = self.failsafes.on_gcs_heartbeat(link_us)
        if cleared:
            self.status(cleared, Severity.NOTICE)

    def check_gcs(self, link_us: int) -> None:
        """Trigger the GCS failsafe if the heartbeat has been silent too long."""
        self._apply_failsafe(self.failsafes.check_gcs(link_us, self.params, self.armed and not self.landed,
                                                      self.mode_id))


__all__ = ["Commander", "FlightContext"]
