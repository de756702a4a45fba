"""One scripted launch flight over MAVLink, the same for ArduCopter and for our own autopilot.

The conversation is a ground station's, and nothing in it is ours alone, so it flies the
real ArduCopter (on our physics, ``--model JSON``) and our built-in autopilot alike:

1. ask for the streams (REQUEST_DATA_STREAM, and ATTITUDE / LOCAL_POSITION_NED at 50 Hz by
   SET_MESSAGE_INTERVAL: ArduCopter sends nothing unasked);
2. GUIDED and arm, again every second until the vehicle's own prearm checks pass (ArduCopter's
   EKF3 needs about 40 s of simulated time to use its GPS; ``ARMING_CHECK`` is left alone);
3. NAV_TAKEOFF to ``alt_m``, wait to get there, settle;
4. hold ``hold_s``: the largest horizontal and vertical deviation from the hold point and the
   largest tilt (an oscillation shows as tilt);
5. fire the launcher as a ground station would on a real vehicle: ``DO_SET_SERVO 9 1900``
   (the launcher's servo output; ArduCopter does not know our launch command);
6. watch ``after_s``: the altitude's extremes, the tilt, when it is back within 1 m of its
   altitude, and what the vehicle says (a crash, an EKF failsafe, a disarm);
7. LAND and wait for the disarm on the ground.

Every wait has a wall-clock limit and, when it runs out, raises :class:`FlightError` with the
vehicle's last STATUSTEXTs and whatever ``diagnostics`` adds (a console, a log).  Times in the
result are simulated seconds (the messages' ``time_boot_ms``).

The launch report (``LR_*`` NAMED_VALUE_FLOATs, from the simulation's truth) and the rocket's
HEARTBEATs come from the rocket's system: on the vehicle's own link under our autopilot, on
the JSON backend's side link under ArduCopter (:class:`LinkWatcher` reads either).
"""

from __future__ import annotations

import math
import threading
import time
from collections import deque
from dataclasses import asdict, dataclass, field
from typing import Any, Callable

from sitl.mavlink.client import ClientError, VehicleClient
from sitl.mavlink.dialect import MAV, MAV_TYPE_ROCKET

#: how close to its altitude the vehicle must come back after the launch (m)
RECOVERY_ALT_M = 1.0
#: messages a hold's sampling needs, and their rate (Hz)
FAST_MESSAGES = ("ATTITUDE", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT")
FAST_RATE_HZ = 50.0
#: words in a STATUSTEXT that mean the flight went wrong
ALARMS = ("crash", "ekf failsafe", "ekf variance", "failsafe", "potential thrust loss")


class FlightError(RuntimeError):
    """A step of the flight did not happen in time; the message says what the vehicle said."""


@dataclass(frozen=True)
class FlightPlan:
    """What to fly (heights in m above home, durations in simulated s)."""

    alt_m: float = 50.0
    settle_s: float = 8.0
    hold_s: float = 20.0
    after_s: float = 30.0
    launcher_servo: int = 9
    launcher_pwm: int = 1900
    #: wall-clock limits: becoming armable, and any other single step
    ready_timeout_s: float = 240.0
    step_timeout_s: float = 120.0


@dataclass
class FlightResult:
    """What the flight measured (m, degrees, simulated s)."""

    armed_at_s: float = math.nan
    arm_refusals: list[str] = field(default_factory=list)
    takeoff_s: float = math.nan
    hold_horizontal_m: float = math.nan
    hold_vertical_m: float = math.nan
    hold_max_tilt_deg: float = math.nan
    launch_at_s: float = math.nan
    alt_before_m: float = math.nan
    alt_min_after_m: float = math.nan
    alt_max_after_m: float = math.nan
    max_tilt_after_deg: float = math.nan
    back_within_1m_s: float | None = None
    final_alt_error_m: float = math.nan
    drift_after_m: float = math.nan
    alarms: list[str] = field(default_factory=list)
    disarmed_in_air: bool = False
    landed_disarmed: bool = False
    landed_alt_m: float = math.nan
    statustexts: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class _Sample:
    t_s: float
    alt_m: float
    north_m: float
    east_m: float
    tilt_deg: float


class GuidedLaunchFlight:
    """Fly :class:`FlightPlan` with ``client`` (connected to the autopilot's system)."""

    def __init__(self, client: VehicleClient, plan: FlightPlan = FlightPlan(),
                 diagnostics: Callable[[], str] | None = None,
                 say: Callable[[str], None] | None = None) -> None:
        self.client = client
        self.plan = plan
        self.diagnostics = diagnostics
        self.say = say or (lambda _text: None)
        self.result = FlightResult()
        self.texts: deque[str] = deque(maxlen=30)
        self.t_s = 0.0
        self.armed = False
        self.mode = -1
        self._tilt = 0.0
        self._ned = (math.nan, math.nan, math.nan)
        self._alt = math.nan
        self._samples: list[_Sample] | None = None
        #: the launch report's last values, where it comes on this link (our own autopilot's)
        self.report: dict[str, float] = {}
        client.on_message = self._seen

    # -- what arrives -------------------------------------------------------------------------
    def _seen(self, m: Any) -> None:
        kind = m.get_type()
        if kind == "NAMED_VALUE_FLOAT" and m.name.startswith("LR_"):
            self.report[m.name] = m.value   # the launch report, from the rocket's system on this link
        if m.get_srcSystem() != self.client.target_system:
            return
        stamp = getattr(m, "time_boot_ms", None)
        if stamp is not None and kind != "NAMED_VALUE_FLOAT":
            self.t_s = max(self.t_s, stamp * 1e-3)
        if kind == "STATUSTEXT":
            text = m.text.rstrip("\x00")
            self.texts.append(f"{self.t_s:7.1f} s  {text}")
            self.result.statustexts.append(text)
            if any(a in text.lower() for a in ALARMS):
                self.result.alarms.append(text)
        elif kind == "HEARTBEAT" and m.type != MAV.MAV_TYPE_GCS:
            self.armed = bool(m.base_mode & MAV.MAV_MODE_FLAG_SAFETY_ARMED)
            self.mode = m.custom_mode
        elif kind == "ATTITUDE":
            self._tilt = _tilt_deg(m.roll, m.pitch)
            self._sample()
        elif kind == "LOCAL_POSITION_NED":
            self._ned = (m.x, m.y, m.z)
        elif kind == "GLOBAL_POSITION_INT":
            self._alt = m.relative_alt * 1e-3
            self._sample()

    def _sample(self) -> None:
        if self._samples is not None and math.isfinite(self._alt):
            self._samples.append(_Sample(self.t_s, self._alt, self._ned[0], self._ned[1], self._tilt))

    def _pump(self, seconds: float) -> None:
        """Read (and record) for ``seconds`` of wall time."""
        self.client.recv("__none__", seconds)

    def _fail(self, what: str) -> FlightError:
        lines = [f"{what} (simulated time {self.t_s:.1f} s)", "the vehicle's last STATUSTEXTs:",
                 *("  " + t for t in self.texts)]
        if self.diagnostics is not None:
            lines.append(self.diagnostics())
        return FlightError("\n".join(lines))

    def _wait(self, what: str, ok: Callable[[], bool], timeout_s: float | None = None) -> None:
        end = time.monotonic() + (timeout_s or self.plan.step_timeout_s)
        while not ok():
            if time.monotonic() > end:
                raise self._fail(f"timed out waiting for {what}")
            self._pump(0.05)

    def _wait_sim(self, seconds: float) -> None:
        """Until ``seconds`` of simulated time have passed."""
        t_end = self.t_s + seconds
        self._wait(f"{seconds:g} s of simulated time", lambda: self.t_s >= t_end)

    def _command(self, what: str, command: int, *params: float) -> int:
        try:
            return self.client.command(command, *params, timeout_s=2.0, retries=3)
        except ClientError as exc:
            raise self._fail(f"{what}: {exc}") from None

    # -- the flight ---------------------------------------------------------------------------
    def request_streams(self) -> None:
        mav = self.client.conn.mav
        mav.request_data_stream_send(self.client.target_system, self.client.target_component,
                                     MAV.MAV_DATA_STREAM_ALL, 10, 1)
        for name in FAST_MESSAGES:
            msg_id = getattr(MAV, f"MAVLINK_MSG_ID_{name}")
            self._command(f"SET_MESSAGE_INTERVAL {name}", MAV.MAV_CMD_SET_MESSAGE_INTERVAL, msg_id,
                          1e6 / FAST_RATE_HZ)

    def arm_when_ready(self) -> None:
        """GUIDED and arm, retried each second until the vehicle's own checks let it."""
        end = time.monotonic() + self.plan.ready_timeout_s
        while True:
            self._command("GUIDED", MAV.MAV_CMD_DO_SET_MODE, MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 4)
            result = self._command("arm", MAV.MAV_CMD_COMPONENT_ARM_DISARM, 1, 0)
            if result == MAV.MAV_RESULT_ACCEPTED:
                # Armed now (the ACK says so); a heartbeat may be a wall second away, and a
                # vehicle left on the ground disarms itself after a few simulated seconds.
                self.armed = True
                self.result.armed_at_s = self.t_s
                self.say(f"armed at {self.t_s:.1f} s")
                return
            refusal = next((t for t in reversed(self.texts) if "Arm" in t), None)
            if refusal is not None:
                refusal = refusal.split("  ", 1)[-1]
                if not self.result.arm_refusals or self.result.arm_refusals[-1] != refusal:
                    self.result.arm_refusals.append(refusal)
            if time.monotonic() > end:
                raise self._fail("the vehicle never became armable")
            self._pump(1.0)

    def take_off(self) -> None:
        plan = self.plan
        if self._command("takeoff", MAV.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, 0, 0, 0, plan.alt_m) \
                != MAV.MAV_RESULT_ACCEPTED:
            raise self._fail("takeoff refused")
        t0 = self.t_s
        self._wait(f"{plan.alt_m:g} m", lambda: self._alt >= plan.alt_m - 0.5)
        self.result.takeoff_s = self.t_s - t0
        self.say(f"at {self._alt:.1f} m after {self.result.takeoff_s:.1f} s")
        self._wait_sim(plan.settle_s)

    def hold(self) -> None:
        plan = self.plan
        samples = self._record(plan.hold_s)
        n0 = sum(s.north_m for s in samples) / len(samples)
        e0 = sum(s.east_m for s in samples) / len(samples)
        r = self.result
        r.hold_horizontal_m = max(math.hypot(s.north_m - n0, s.east_m - e0) for s in samples)
        r.hold_vertical_m = max(abs(s.alt_m - plan.alt_m) for s in samples)
        r.hold_max_tilt_deg = max(s.tilt_deg for s in samples)
        self.say(f"held {plan.hold_s:g} s: {r.hold_horizontal_m:.2f} m across, {r.hold_vertical_m:.2f} m up/down, "
                 f"tilt {r.hold_max_tilt_deg:.2f} deg at most")

    def _record(self, seconds: float) -> list[_Sample]:
        self._samples = []
        try:
            self._wait_sim(seconds)
            return self._samples
        finally:
            self._samples = None

    def fire_and_watch(self) -> None:
        plan, r = self.plan, self.result
        r.alt_before_m = self._alt
        n0, e0 = self._ned[0], self._ned[1]
        if self._command("DO_SET_SERVO", MAV.MAV_CMD_DO_SET_SERVO, plan.launcher_servo, plan.launcher_pwm) \
                != MAV.MAV_RESULT_ACCEPTED:
            raise self._fail("DO_SET_SERVO refused")
        r.launch_at_s = self.t_s
        after = self._record(plan.after_s)
        if not self.armed:
            r.disarmed_in_air = True
        r.alt_min_after_m = min(s.alt_m for s in after)
        r.alt_max_after_m = max(s.alt_m for s in after)
        r.max_tilt_after_deg = max(s.tilt_deg for s in after)
        r.final_alt_error_m = after[-1].alt_m - r.alt_before_m
        r.drift_after_m = math.hypot(after[-1].north_m - n0, after[-1].east_m - e0)
        away = [s for s in after if abs(s.alt_m - r.alt_before_m) > RECOVERY_ALT_M]
        if not away:
            r.back_within_1m_s = 0.0
        elif abs(after[-1].alt_m - r.alt_before_m) <= RECOVERY_ALT_M:
            r.back_within_1m_s = away[-1].t_s - r.launch_at_s
        self.say(f"after the launch: altitude {r.alt_min_after_m:.2f}-{r.alt_max_after_m:.2f} m, "
                 f"tilt {r.max_tilt_after_deg:.1f} deg at most")

    def land(self) -> None:
        self._command("LAND", MAV.MAV_CMD_DO_SET_MODE, MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 9)
        self._wait("the disarm after landing", lambda: not self.armed,
                   timeout_s=max(self.plan.step_timeout_s, 2 * self.plan.alt_m))
        self._pump(0.3)
        self.result.landed_disarmed = True
        self.result.landed_alt_m = self._alt
        self.say(f"landed and disarmed at {self.t_s:.1f} s")

    def fly(self) -> FlightResult:
        """The whole flight (steps 1-7 of the module docstring)."""
        self.client.wait_heartbeat(30.0)
        self.request_streams()
        self.arm_when_ready()
        self.take_off()
        self.hold()
        self.fire_and_watch()
        self.land()
        return self.result


def _tilt_deg(roll_rad: float, pitch_rad: float) -> float:
    """The angle between the body's z axis and the vertical (deg)."""
    c = math.cos(roll_rad) * math.cos(pitch_rad)
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


class LinkWatcher(threading.Thread):
    """Reads a link in the background and keeps what the rocket's system says.

    ``rocket_sysid``: the rocket's system (101 + N).  Keeps its HEARTBEAT types, its STATUSTEXTs
    and the launch report (the last value of each ``LR_*``).
    """

    def __init__(self, url: str, rocket_sysid: int) -> None:
        super().__init__(daemon=True, name=f"watch {url}")
        self.client = VehicleClient(url, target_system=rocket_sysid)
        self.rocket_sysid = rocket_sysid
        self.heartbeat_types: set[int] = set()
        #: every system heard on the link (only the rocket's, where the link is the side link)
        self.sources: set[int] = set()
        self.texts: list[str] = []
        self.report: dict[str, float] = {}
        self._halt = threading.Event()

    def run(self) -> None:
        while not self._halt.is_set():
            m = self.client.recv(["HEARTBEAT", "STATUSTEXT", "NAMED_VALUE_FLOAT"], 0.2, sysid=0)
            if m is None:
                continue
            self.sources.add(m.get_srcSystem())
            if m.get_srcSystem() != self.rocket_sysid:
                continue
            kind = m.get_type()
            if kind == "HEARTBEAT":
                self.heartbeat_types.add(m.type)
            elif kind == "STATUSTEXT":
                self.texts.append(m.text.rstrip("\x00"))
            elif m.name.startswith("LR_"):
                self.report[m.name] = m.value

    @property
    def saw_rocket(self) -> bool:
        return MAV_TYPE_ROCKET in self.heartbeat_types

    def wait_report_done(self, timeout_s: float) -> bool:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            if self.report.get("LR_DONE") == 1.0:
                return True
            time.sleep(0.05)
        return False

    def stop(self) -> None:
        self._halt.set()
        self.join(2.0)
        self.client.close()
