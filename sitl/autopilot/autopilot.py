"""The autopilot: arming, modes, missions, failsafes, launch sequencing, control.

``Autopilot.update(t_us, state, battery)`` is one control tick (400 Hz): it
reads the vehicle's state (truth: no estimator, as a well-tuned EKF would give
within centimetres), runs the active mode and the control cascade, and returns
motor throttles.  Commands (arm, set_mode, takeoff, goto, ...) return an
:class:`Outcome` with a result a link maps onto MAV_RESULT, and a reason.

No I/O, no clock, no MAVLink types: time is passed in, messages for people go
to :attr:`Autopilot.events`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

from sitl.autopilot import failsafe, launch, mission, modes
from sitl.autopilot.control import attitude as attitude_mod
from sitl.autopilot.control import position as position_mod
from sitl.autopilot.control.attitude import (
    AttitudeController, attitude_from_accel, collective_thrust, mix,
)
from sitl.autopilot.control.model import ControlModel
from sitl.autopilot.control.position import ANGLE, POS, THRUST, NavTarget, PositionController
from sitl.autopilot.events import (
    MissionCurrent, MissionFinished, MissionReached, Severity, StatusText,
)
from sitl.autopilot.failsafe import BatteryMonitor, GcsMonitor
from sitl.autopilot.launch import LaunchPhase, LaunchSequencer
from sitl.autopilot.mission import MissionExecutor, MissionItem
from sitl.autopilot.modes import ARMABLE, MODE_CLASSES, Lander, ModeId, PilotInput, ReturnToLaunch
from sitl.autopilot.nav import PathFollower, stopping_point
from sitl.autopilot.params import ParamDef, ParamStore
from sitl.core.frames import Quat, Vec3, euler_from_quat, quat_from_euler
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.physics.battery import BatteryState
from sitl.physics.launch import Refusal
from sitl.physics.model import VehicleState
from sitl.physics.params import VehicleParams

PARAMS = (
    ParamDef("DISARM_DELAY", 10, 0, 127, "s", "Disarm after this long landed and idle (0: never)"),
)

ALL_PARAMS: tuple[ParamDef, ...] = (
    attitude_mod.PARAMS + position_mod.PARAMS + modes.PARAMS + mission.PARAMS + failsafe.PARAMS
    + launch.PARAMS + PARAMS
)

#: The battery monitor runs at this period (its time constants are minutes, not milliseconds).
BATTERY_CHECK_US = 100_000
#: Height (m) above which the vehicle counts as flying, and the land detector's limits.
LIFTOFF_ALT_M = 0.2
LAND_DETECT_ALT_M = 0.3
LAND_DETECT_SPEED_MPS = 0.3
LAND_DETECT_S = 0.5


class Result(enum.IntEnum):
    """Command results, numbered like MAV_RESULT so the link can pass them through."""

    ACCEPTED = 0
    TEMPORARILY_REJECTED = 1
    DENIED = 2
    UNSUPPORTED = 3
    FAILED = 4
    UNSUPPORTED_FRAME = 9  # MAV_RESULT_COMMAND_UNSUPPORTED_MAV_FRAME


@dataclass(frozen=True, slots=True)
class Outcome:
    """The answer to a command."""

    result: Result
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.result is Result.ACCEPTED


ACCEPTED = Outcome(Result.ACCEPTED)


@dataclass(frozen=True, slots=True)
class LaunchRequest:
    """A launch the autopilot wants the simulation to perform (a mission item)."""

    rocket_speed_mps: float
    overrides: dict[str, Any]
    seq: int


class Autopilot:
    """ArduCopter-style flight software for one vehicle (see the module docstring)."""

    def __init__(self, vehicle: VehicleParams, home: GeoPoint,
                 param_overrides: dict[str, float] | None = None, rocket_loaded: bool = True) -> None:
        self.vehicle = vehicle
        self.local = LocalFrame(home)
        self.params = ParamStore(ALL_PARAMS)
        self.params.set("BATT_CAPACITY", vehicle.battery.capacity_mah)
        if param_overrides:
            self.params.apply(param_overrides, "vehicle params")
        self.attitude = AttitudeController(self.params)
        self._spin_min = self.params.get("MOT_SPIN_MIN")
        self.params.on_change(self._on_param)
        self.position_ctl = PositionController(self.params)
        self.mission = MissionExecutor()
        self.lander = Lander()
        self.rtl = ReturnToLaunch()
        self.launch = LaunchSequencer()
        self.gcs = GcsMonitor()
        self.pilot = PilotInput()
        self.events: list[Any] = []
        self._models = {True: ControlModel.from_vehicle(vehicle, True),
                        False: ControlModel.from_vehicle(vehicle, False)}
        self._modes = {mid: cls() for mid, cls in MODE_CLASSES.items()}
        self.now_us = 0
        self.reset(VehicleState(landed=True), armed=False, mode=ModeId.STABILIZE,
                   rocket_loaded=rocket_loaded)

    def _on_param(self, name: str, value: float) -> None:
        if name == "MOT_SPIN_MIN":
            self._spin_min = value

    # --- state ---------------------------------------------------------------------

    def reset(self, state: VehicleState, *, armed: bool, mode: ModeId, rocket_loaded: bool) -> None:
        """Put the autopilot in a known state (a scenario's start)."""
        self.state = state
        self.battery = BatteryState()
        self.battery_monitor = BatteryMonitor()
        self.model = self._models[rocket_loaded]
        self.armed = armed
        self.landed = state.landed
        self.home_ned: Vec3 = (0.0, 0.0, 0.0)
        self.yaw_target = euler_from_quat(state.q_wxyz)[2]
        self.nav_speed_mps: float | None = None
        self.recovery_point: Vec3 | None = None
        self.pending_launch: LaunchRequest | None = None
        self.gcs_failsafe = False
        self._liftoff = False
        self._idle_since_us: int | None = None
        self._land_since_us: int | None = None
        self._last_collective = 0.0
        self._saturated = False
        self._launch_requested_us: int | None = None
        self._next_battery_check_us = 0
        self.launch.reset()
        self.attitude.reset()
        self.position_ctl.reset()
        self.mission.reset()
        self.mode = self._modes[mode]
        self.mode.enter(self)
        self._reset_pilot()

    def _reset_pilot(self) -> None:
        self.pilot = PilotInput()

    @property
    def mode_id(self) -> ModeId:
        return self.mode.mode_id

    def position(self) -> Vec3:
        return self.state.pos_ned_m

    def velocity(self) -> Vec3:
        return self.state.vel_ned_mps

    def altitude_above_home(self) -> float:
        return -(self.state.pos_ned_m[2] - self.home_ned[2])

    def distance_to(self, p: Vec3) -> float:
        return math.sqrt(sum((a - b) ** 2 for a, b in zip(self.position(), p)))

    def stopping_point(self) -> Vec3:
        """Where the vehicle would stop braking at the navigation accelerations."""
        if self.landed:
            return self.position()
        pc = self.position_ctl
        return stopping_point(self.position(), self.velocity(), pc.accel_xy, pc.accel_z)

    def hold_point(self) -> Vec3:
        """The point a holding mode keeps (the recovery point after a launch)."""
        return self.recovery_point if self.recovery_point is not None else self.stopping_point()

    def hold_target(self) -> NavTarget:
        return NavTarget(POS, POS, self.hold_point(), yaw_rad=self.yaw_target)

    def path_to(self, target: Vec3, speed_mps: float | None = None) -> PathFollower:
        """A straight-line path from the current position to ``target``."""
        pc = self.position_ctl
        speed = speed_mps or self.nav_speed_mps or pc.speed_h
        return PathFollower(self.position(), target, speed, pc.speed_up, pc.speed_dn, pc.accel_xy, pc.accel_z)

    # --- events --------------------------------------------------------------------

    def status(self, text: str, severity: int = Severity.INFO) -> None:
        self.events.append(StatusText(int(severity), text))

    def emit_mission_current(self, index: int) -> None:
        self.events.append(MissionCurrent(self.mission.items[index].seq))

    def emit_mission_reached(self, seq: int) -> None:
        self.events.append(MissionReached(seq))

    def emit_mission_finished(self) -> None:
        self.events.append(MissionFinished())
        self.status("Mission complete", Severity.INFO)

    def drain_events(self) -> list[Any]:
        out, self.events = self.events, []
        return out

    # --- commands ------------------------------------------------------------------

    def arm(self, force: bool = False) -> Outcome:
        """Arm the motors (ArduCopter's checks unless ``force``)."""
        if self.armed:
            return ACCEPTED
        if not force:
            problem = None
            if not self.state.is_finite():
                problem = "state not finite"
            elif not self.landed:
                problem = "vehicle is not on the ground"
            elif self.mode_id not in ARMABLE:
                problem = f"mode {self.mode_id.name} not armable"
            elif self.battery_monitor.level > 0:
                problem = "battery failsafe"
            elif 0 < self.params.get("BATT_ARM_VOLT") and 0 < self.battery.voltage_v < self.params.get("BATT_ARM_VOLT"):
                problem = "battery voltage below BATT_ARM_VOLT"
            if problem:
                self.status(f"PreArm: {problem}", Severity.CRITICAL)
                return Outcome(Result.FAILED, f"PreArm: {problem}")
        self.armed = True
        self._idle_since_us = self.now_us
        self._liftoff = False
        self.attitude.reset()
        self.position_ctl.reset()
        self.yaw_target = euler_from_quat(self.state.q_wxyz)[2]
        self.mode.enter(self)
        self.status("Arming motors", Severity.INFO)
        return ACCEPTED

    def disarm(self, force: bool = False) -> Outcome:
        """Stop the motors; refused in flight unless ``force``."""
        if not self.armed:
            return ACCEPTED
        if not self.landed and not force:
            return Outcome(Result.DENIED, "Disarm: vehicle is flying (force to override)")
        self._disarm("Disarming motors")
        return ACCEPTED

    def _disarm(self, text: str) -> None:
        self.armed = False
        self._liftoff = False
        self.status(text, Severity.INFO)

    def set_mode(self, mode: int) -> Outcome:
        """Change flight mode (ArduCopter number)."""
        try:
            mid = ModeId(mode)
        except ValueError:
            return Outcome(Result.DENIED, f"Unknown or unsupported mode {mode}")
        if mid is self.mode_id:
            return ACCEPTED
        new = self._modes[mid]
        problem = new.enter(self)
        if problem:
            self.status(f"Mode change to {mid.name} failed: {problem}", Severity.WARNING)
            return Outcome(Result.FAILED, f"Mode change to {mid.name} failed: {problem}")
        self.mode = new
        if mid is not ModeId.AUTO and self.mission.started:
            self.mission.restart_current()  # AUTO resumes the current item from where it is then
        return ACCEPTED

    def begin_takeoff(self) -> None:
        """The vehicle may leave the ground now (takeoff item, takeoff command)."""
        self._liftoff = True

    def takeoff(self, alt_m: float) -> Outcome:
        """GUIDED takeoff to ``alt_m`` above home."""
        if not (math.isfinite(alt_m) and 0.0 < alt_m <= 1000.0):
            return Outcome(Result.DENIED, f"takeoff altitude {alt_m} m is not in (0, 1000]")
        if self.mode_id is not ModeId.GUIDED:
            return Outcome(Result.DENIED, "takeoff needs GUIDED mode")
        if not self.armed:
            return Outcome(Result.TEMPORARILY_REJECTED, "arm first")
        guided = self._modes[ModeId.GUIDED]
        target = (self.position()[0], self.position()[1], self.home_ned[2] - alt_m)
        if not self.landed:
            if self._liftoff and guided.hold == target:
                return ACCEPTED  # the same takeoff, sent again
            return Outcome(Result.TEMPORARILY_REJECTED, "already flying")
        self.begin_takeoff()
        guided.goto(self, target)
        self.status(f"Takeoff to {alt_m:.1f} m", Severity.INFO)
        return ACCEPTED

    def goto(self, target_ned: Vec3, speed_mps: float | None = None, yaw_rad: float | None = None) -> Outcome:
        """GUIDED: fly a straight line to ``target_ned`` and hold there."""
        if not all(math.isfinite(c) for c in target_ned):
            return Outcome(Result.DENIED, "target is not finite")
        if self.mode_id is not ModeId.GUIDED:
            return Outcome(Result.TEMPORARILY_REJECTED, "goto needs GUIDED mode")
        if not self.armed or self.landed:
            return Outcome(Result.TEMPORARILY_REJECTED, "not flying")
        if yaw_rad is not None and math.isfinite(yaw_rad):
            self.yaw_target = yaw_rad
        self._modes[ModeId.GUIDED].goto(self, target_ned, speed_mps)
        return ACCEPTED

    def set_velocity(self, vel_ned: Vec3, yaw_rad: float | None = None) -> Outcome:
        """GUIDED: fly at ``vel_ned`` (m/s) for up to 3 s (a setpoint stream keeps it going)."""
        if not all(math.isfinite(c) for c in vel_ned):
            return Outcome(Result.DENIED, "velocity is not finite")
        if self.mode_id is not ModeId.GUIDED:
            return Outcome(Result.TEMPORARILY_REJECTED, "velocity setpoints need GUIDED mode")
        if not self.armed or self.landed:
            return Outcome(Result.TEMPORARILY_REJECTED, "not flying")
        if yaw_rad is not None and math.isfinite(yaw_rad):
            self.yaw_target = yaw_rad
        self._modes[ModeId.GUIDED].set_velocity(self, vel_ned)
        return ACCEPTED

    def set_nav_speed(self, speed_mps: float) -> Outcome:
        """Horizontal navigation speed for GUIDED and AUTO (DO_CHANGE_SPEED)."""
        if not (math.isfinite(speed_mps) and 0.0 < speed_mps <= 20.0):
            return Outcome(Result.DENIED, f"speed {speed_mps} m/s is not in (0, 20]")
        self.nav_speed_mps = speed_mps
        for path in (getattr(self._modes[ModeId.GUIDED], "path", None), self.mission._path):
            if path is not None:
                path.set_speed(speed_mps)
        return ACCEPTED

    def set_home(self, home_ned: Vec3) -> Outcome:
        """Move home (RTL's destination and the reference of relative altitudes)."""
        if not all(math.isfinite(c) for c in home_ned):
            return Outcome(Result.DENIED, "home is not finite")
        self.home_ned = home_ned
        return ACCEPTED

    def load_mission(self, items: list[MissionItem]) -> None:
        """Replace the mission (a completed upload)."""
        self.mission.load(items)
        if self.mode_id is ModeId.AUTO and not items:
            self.set_mode(ModeId.LOITER)

    def start_mission(self, first: int | None = None) -> Outcome:
        """MISSION_START: AUTO from ``first`` (or the start)."""
        if not self.mission.items or self.mission.first_index() >= len(self.mission.items):
            return Outcome(Result.DENIED, "no mission loaded")
        if not self.armed:
            return Outcome(Result.TEMPORARILY_REJECTED, "arm first")
        self.mission.reset()
        if first is not None and first > 0 and not self.mission.set_current(first):
            return Outcome(Result.DENIED, f"no mission item {first}")
        if self.mode_id is not ModeId.AUTO:
            out = self.set_mode(ModeId.AUTO)
            if not out.ok:
                return out
        if self.landed:
            self.begin_takeoff()
        return ACCEPTED

    def set_mission_current(self, seq: int) -> Outcome:
        """MISSION_SET_CURRENT / DO_SET_MISSION_CURRENT."""
        if not self.mission.set_current(seq):
            return Outcome(Result.DENIED, f"no mission item {seq}")
        self.events.append(MissionCurrent(self.mission.current_seq))
        return ACCEPTED

    # --- failsafes -----------------------------------------------------------------

    def on_gcs_heartbeat(self, link_us: int) -> None:
        """A ground station's heartbeat arrived (link timeline, µs)."""
        self.gcs.heartbeat(link_us)
        if self.gcs_failsafe:
            self.gcs_failsafe = False
            self.status("GCS failsafe cleared", Severity.NOTICE)

    def check_gcs(self, link_us: int) -> None:
        """Trigger the GCS failsafe if the heartbeat has been silent too long."""
        action = self.params.get_int("FS_GCS_ENABLE")
        if self.gcs_failsafe or action == 0 or not self.armed or self.landed:
            return
        if not self.gcs.lost(link_us, self.params.get("FS_GCS_TIMEOUT")):
            return
        self.gcs_failsafe = True
        if action == 2 and self.mode_id is ModeId.AUTO:
            self.status("Failsafe: GCS lost, continuing mission", Severity.CRITICAL)
        elif action == 5:
            self._failsafe_mode(ModeId.LAND, "GCS lost")
        else:
            self._failsafe_mode(ModeId.RTL, "GCS lost")

    def _failsafe_mode(self, mode: ModeId, why: str) -> None:
        self.status(f"Failsafe: {why}, {mode.name}", Severity.CRITICAL)
        if self.mode_id is not mode and not self.set_mode(mode).ok and mode is ModeId.RTL:
            self.set_mode(ModeId.LAND)

    def _check_battery(self) -> None:
        p = self.params
        remaining = p.get("BATT_CAPACITY") - self.battery.consumed_mah
        before = self.battery_monitor.level
        level = self.battery_monitor.update(self.now_us, self.battery.voltage_v, remaining, p)
        if level <= before or not self.armed or self.landed:
            return
        name = "critical" if level == 2 else "low"
        action = p.get_int("BATT_FS_CRT_ACT" if level == 2 else "BATT_FS_LOW_ACT")
        text = f"Battery {name}: {self.battery.voltage_v:.2f} V, {max(remaining, 0):.0f} mAh left"
        if action == 1:
            self._failsafe_mode(ModeId.LAND, text)
        elif action == 2:
            self._failsafe_mode(ModeId.RTL, text)
        else:
            self.status(text, Severity.WARNING)

    # --- launch --------------------------------------------------------------------

    def launch_interlocks(self) -> Refusal | None:
        """The autopilot's reasons to refuse a launch now."""
        return self.launch.interlocks(self.armed, self.landed, self.altitude_above_home(),
                                      self.params.get("LNCH_MIN_ALT"), self.mode_id)

    def begin_launch(self, t_us: int, point: Vec3, open_loop_us: int) -> None:
        """The rocket left: 4 kg from now on; recover to ``point`` after the window."""
        self.model = self._models[False]
        self.launch.begin(t_us, point, open_loop_us)
        self.attitude.reset()
        self.position_ctl.reset()

    def request_launch_from_mission(self, item: MissionItem) -> None:
        """A launch item became current: ask the simulation to launch."""
        overrides = launch_overrides(item.param2, item.param3, item.param4, item.x if item.frame == 2 else 0.0)
        self.pending_launch = LaunchRequest(item.param1, overrides, item.seq)
        self._launch_requested_us = self.now_us

    def launch_sequence_done(self, timeout_s: float) -> bool:
        """True when the launch an item asked for is over (or failed, or timed out)."""
        if self.pending_launch is not None:
            return False
        if self.launch.phase in (LaunchPhase.OPEN_LOOP, LaunchPhase.RECOVERING):
            started = self._launch_requested_us or self.now_us
            if (self.now_us - started) * 1e-6 > timeout_s:
                self.status("Mission: launch recovery timed out, continuing", Severity.WARNING)
                return True
            return False
        return True

    @property
    def open_loop(self) -> bool:
        return self.launch.phase is LaunchPhase.OPEN_LOOP and self.now_us < self.launch.open_loop_end_us

    # --- the control tick ------------------------------------------------------------

    def update(self, t_us: int, state: VehicleState, battery: BatteryState) -> tuple[float, ...] | None:
        """One control tick; returns throttles, or None while a launch holds them open-loop."""
        dt_s = (t_us - self.now_us) * 1e-6 if t_us > self.now_us else 0.0025
        self.now_us = t_us
        self.state = state
        self.battery = battery
        self._update_landed()
        if t_us >= self._next_battery_check_us:
            self._next_battery_check_us = t_us + BATTERY_CHECK_US
            self._check_battery()
        if self.launch.active and self.launch.update(t_us, state.pos_ned_m, state.vel_ned_mps, state.q_wxyz,
                                                      self.landed):
            self.status(f"Launch: recovered in {self.launch.recovery_time_s:.2f} s", Severity.INFO)
        if self.open_loop:
            self.attitude.reset()
            self.position_ctl.reset()
            return None
        self.recovery_point = self.launch.point if self.launch.phase is LaunchPhase.RECOVERING else None
        if not self.armed:
            self.attitude.reset()
            self.position_ctl.reset()
            return (0.0, 0.0, 0.0, 0.0)
        if self.landed and not self._liftoff:
            return self._idle_on_ground()
        self._idle_since_us = None
        target = self.mode.update(self, dt_s)
        if not self.armed:  # the mode landed and disarmed
            return (0.0, 0.0, 0.0, 0.0)
        if self.landed and not self._liftoff:
            return self._idle_on_ground()
        return self._control(target, dt_s)

    def _idle_on_ground(self) -> tuple[float, ...]:
        self.attitude.reset()
        self.position_ctl.reset()
        self.yaw_target = euler_from_quat(self.state.q_wxyz)[2]
        if self._idle_since_us is None:
            self._idle_since_us = self.now_us
        delay = self.params.get("DISARM_DELAY")
        if delay > 0 and (self.now_us - self._idle_since_us) * 1e-6 >= delay:
            self._disarm("Auto disarmed: landed and idle")
            return (0.0, 0.0, 0.0, 0.0)
        spin = self.params.get("MOT_SPIN_ARM")
        return (spin, spin, spin, spin)

    def _update_landed(self) -> None:
        s = self.state
        alt = -s.pos_ned_m[2]
        if self.landed:
            if alt > LIFTOFF_ALT_M:
                self.landed = False
                self._land_since_us = None
            return
        speed = math.sqrt(sum(v * v for v in s.vel_ned_mps))
        low_thrust = self._last_collective < 0.8 * self.model.weight_n
        if alt < LAND_DETECT_ALT_M and speed < LAND_DETECT_SPEED_MPS and (low_thrust or s.landed):
            if self._land_since_us is None:
                self._land_since_us = self.now_us
            if (self.now_us - self._land_since_us) * 1e-6 >= LAND_DETECT_S:
                self.landed = True
                self._liftoff = False
                self._idle_since_us = self.now_us
                self._on_touchdown()
        else:
            self._land_since_us = None

    @property
    def landing(self) -> bool:
        """True while the vehicle is deliberately descending to land (LAND, RTL's or a mission's)."""
        if self.landed:
            return False
        if self.mode_id is ModeId.LAND:
            return True
        if self.mode_id is ModeId.RTL:
            return self.rtl.phase == "land"
        return self.mode_id is ModeId.AUTO and self.mission.landing

    def _on_touchdown(self) -> None:
        """The land detector fired: a deliberate landing ends disarmed, as in ArduCopter."""
        if self.mode_id is ModeId.AUTO:
            self.mission.on_landed(self)
        if self.mode_id in (ModeId.LAND, ModeId.RTL, ModeId.AUTO):
            self.on_landed_after_landing()

    def on_landed_after_landing(self) -> None:
        """A landing (LAND, RTL, a mission's NAV_LAND) touched down: disarm."""
        if self.armed:
            self._disarm("Landed: disarming")

    def _control(self, t: NavTarget, dt_s: float) -> tuple[float, ...]:
        s, m = self.state, self.model
        g = m.gravity_mps2
        frozen = self._saturated
        if t.horizontal == ANGLE:
            roll, pitch = t.roll_pitch_rad
            q_des: Quat = quat_from_euler(roll, pitch, t.yaw_rad)
            tilt_cos = max(math.cos(roll) * math.cos(pitch), 0.5)
            if t.vertical == THRUST:
                collective = t.thrust_fraction * m.weight_n / tilt_cos
            else:
                ad = self.position_ctl.update(t, s.pos_ned_m, s.vel_ned_mps, dt_s, True, frozen)[2]
                collective = m.mass_kg * (g - ad) / tilt_cos
        else:
            accel = self.position_ctl.update(t, s.pos_ned_m, s.vel_ned_mps, dt_s, frozen, frozen)
            q_des, f = attitude_from_accel(accel, t.yaw_rad, g, self.attitude.angle_max_rad)
            collective = collective_thrust(f, s.q_wxyz, m.mass_kg)
        rates = self.attitude.rate_target(s.q_wxyz, q_des, t.yaw_rate_radps)
        torque = self.attitude.torque(rates, s.omega_frd_radps, m, dt_s, frozen)
        throttles, self._saturated = mix(collective, torque, m, self._spin_min)
        self._last_collective = collective
        return throttles


def launch_overrides(model_code: float, recoil_fraction: float, pulse_s: float,
                     window_s: float) -> dict[str, Any]:
    """Launch-command parameters 2-5 → per-launch overrides (0 or NaN: vehicle default).

    ``model_code`` 1 = thesis, 2 = momentum; ``pulse_s`` < 0 asks for an impulse.
    """
    out: dict[str, Any] = {}
    if not mission.unset(model_code):
        out["model"] = {1: "thesis", 2: "momentum"}.get(int(model_code), f"code {model_code:g}") \
            if math.isfinite(model_code) else f"code {model_code}"
    if not mission.unset(recoil_fraction):
        out["recoil_fraction"] = recoil_fraction
    if not mission.unset(pulse_s):
        out["pulse_duration_s"] = 0.0 if pulse_s < 0 else pulse_s
    if not mission.unset(window_s):
        out["thesis_window_s"] = window_s
    return out
