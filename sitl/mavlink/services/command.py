"""COMMAND_LONG and COMMAND_INT → one COMMAND_ACK each; also the SET_MODE message.

Both forms are normalised into a :class:`CommandRequest` and dispatched through a
table keyed by MAV_CMD.  Exactly one COMMAND_ACK answers each command (and each
retransmission), addressed to the sender.  A retransmission, the same command
with the same parameters right after the first from the same sender within 1 s
(MAVSDK retries with ``confirmation`` 0), is answered with the same result and
not executed again.  Unknown commands: UNSUPPORTED.  Refusals come with a
STATUSTEXT that says why.

The launch command, ``MAV_CMD_USER_1`` (31010):
    param1 rocket velocity relative to the launcher (m/s); 0 or NaN: the vehicle's motor fires it
           (``rocket.motor``, the ``tube`` model: the velocity is the tube's result);
    param2 recoil model: 0 the launcher's (``LNCH_RECOIL``), else a model's code
           (:data:`sitl.physics.recoil.MODELS`: 1 thesis, 2 momentum);
    param3 recoil fraction (0 or NaN: the vehicle's);
    param4 pulse duration in s (0 or NaN: the vehicle's; < 0: an impulse);
    param5 the thesis model's open-loop window in s (0 or NaN: the vehicle's).
ACCEPTED when the rocket has left; DENIED for bad or infeasible values,
TEMPORARILY_REJECTED when the vehicle's state forbids it (disarmed, landed,
too low, wrong mode).  The scenario reset, ``MAV_CMD_USER_2`` (31011):
param1 0 the current scenario, 1 ``ground``, 2 ``hover50``.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any, Callable

from sitl.autopilot.events import Severity
from sitl.autopilot.launch_sequence import launch_overrides
from sitl.autopilot.modes import ModeId
from sitl.autopilot.outcome import Outcome, Result
from sitl.core.geo import GeoPoint
from sitl.core.wire import AMSL_FRAMES, RELATIVE_FRAMES, unset
from sitl.mavlink.dialect import MAV, MAV_CMD_LAUNCH, MAV_CMD_RESET
from sitl.mavlink.encoders.system import available_modes
from sitl.mavlink.extra_messages import MSG_ID_AVAILABLE_MODES
from sitl.mavlink.services.service import (
    REPLY,
    Context,
    Inbound,
    Out,
    Service,
    say,
    targets_us,
)

log = logging.getLogger(__name__)

DUPLICATE_WINDOW_US = 1_000_000
FORCE_MAGIC = (21196.0, 2989.0)
RESET_SCENARIOS = {0: None, 1: "ground", 2: "hover50"}
#: A takeoff command without an altitude (and PILOT_TKOFF_ALT 0) climbs this high (m), as ArduCopter.
MIN_TAKEOFF_ALT_M = 2.5
#: ArduPilot refuses a home this far from its origin (the EKF origin); so do we.
HOME_MAX_DISTANCE_M = 50_000.0


def failure_params(unit: int, kind: int, instance: int, engine_fail: int) -> dict[str, float] | str:
    """The SIM_* parameter values a MAV_CMD_INJECT_FAILURE means, or why it cannot be done.

    Types OK (clear) and OFF only, for the units the simulator models as faults:
    the GPS (``SIM_GPS1_ENABLE``), the barometer (``SIM_BARO_DISABLE``) and the
    motors (``SIM_ENGINE_FAIL`` bits with ``SIM_ENGINE_MUL`` 0; instance 1-4 one
    motor in ArduCopter's numbering, 0 all).  ArduPilot itself answers this
    command UNSUPPORTED; PX4 does it when ``SYS_FAILURE_EN`` is set.
    """
    if kind not in (MAV.FAILURE_TYPE_OK, MAV.FAILURE_TYPE_OFF):
        return f"failure type {kind} not simulated (only OK and OFF)"
    off = kind == MAV.FAILURE_TYPE_OFF
    if unit == MAV.FAILURE_UNIT_SENSOR_GPS and instance in (0, 1):
        return {"SIM_GPS1_ENABLE": 0.0 if off else 1.0}
    if unit == MAV.FAILURE_UNIT_SENSOR_BARO and instance in (0, 1):
        return {"SIM_BARO_DISABLE": 1.0 if off else 0.0}
    if unit == MAV.FAILURE_UNIT_SYSTEM_MOTOR and 0 <= instance <= 4:
        bits = 0b1111 if instance == 0 else 1 << (instance - 1)
        mask = engine_fail | bits if off else engine_fail & ~bits
        return {"SIM_ENGINE_FAIL": float(mask), "SIM_ENGINE_MUL": 0.0} if off else {"SIM_ENGINE_FAIL": float(mask)}
    return f"unit {unit} instance {instance} not simulated (GPS 4, baro 3, motor 101 with instance 0-4)"


@dataclass(frozen=True, slots=True)
class CommandRequest:
    """A COMMAND_LONG or COMMAND_INT, normalised.  For COMMAND_INT, p5/p6 are x/y as sent."""

    command: int
    p: tuple[float, float, float, float, float, float, float]
    frame: int | None
    is_int: bool

    def lat_lon_deg(self) -> tuple[float, float]:
        """param5/param6 as degrees (COMMAND_INT carries them ×1e7)."""
        if self.is_int:
            return self.p[4] / 1e7, self.p[5] / 1e7
        return self.p[4], self.p[5]


class CommandService(Service):
    """Executes commands on the vehicle's ports and acknowledges them."""

    def __init__(self, telemetry: Any) -> None:
        self.telemetry = telemetry
        self._last: dict[tuple[int, int], tuple[tuple, int, int]] = {}
        self.executed = 0
        self.duplicates = 0
        self._table: dict[int, Callable[[CommandRequest, Inbound, Context], tuple[Outcome, list[Out]]]] = {
            MAV.MAV_CMD_COMPONENT_ARM_DISARM: self._arm_disarm,
            MAV.MAV_CMD_DO_SET_MODE: self._set_mode,
            MAV.MAV_CMD_NAV_TAKEOFF: self._takeoff,
            MAV.MAV_CMD_NAV_LAND: self._mode(ModeId.LAND),
            MAV.MAV_CMD_NAV_RETURN_TO_LAUNCH: self._mode(ModeId.RTL),
            MAV.MAV_CMD_NAV_LOITER_UNLIM: self._mode(ModeId.LOITER),
            MAV.MAV_CMD_MISSION_START: self._mission_start,
            MAV.MAV_CMD_DO_REPOSITION: self._reposition,
            MAV.MAV_CMD_DO_CHANGE_SPEED: self._change_speed,
            MAV.MAV_CMD_DO_SET_HOME: self._set_home,
            MAV.MAV_CMD_GET_HOME_POSITION: self._request(MAV.MAVLINK_MSG_ID_HOME_POSITION),
            MAV.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self._request(MAV.MAVLINK_MSG_ID_AUTOPILOT_VERSION),
            MAV.MAV_CMD_SET_MESSAGE_INTERVAL: self._set_interval,
            MAV.MAV_CMD_GET_MESSAGE_INTERVAL: self._get_interval,
            MAV.MAV_CMD_REQUEST_MESSAGE: self._request_message,
            MAV.MAV_CMD_DO_SET_MISSION_CURRENT: self._set_mission_current,
            MAV.MAV_CMD_CONDITION_YAW: self._condition_yaw,
            MAV.MAV_CMD_DO_SET_ROI_LOCATION: self._roi_location,
            MAV.MAV_CMD_DO_SET_ROI: self._roi_location,
            MAV.MAV_CMD_DO_SET_ROI_NONE: lambda r, i, c: (c.commands.set_roi(None), []),
            MAV.MAV_CMD_DO_SET_SERVO: self._set_servo,
            MAV.MAV_CMD_DO_SET_RELAY: self._set_relay,
            MAV.MAV_CMD_DO_MOTOR_TEST: self._motor_test,
            MAV.MAV_CMD_DO_FENCE_ENABLE: self._fence_enable,
            MAV.MAV_CMD_INJECT_FAILURE: self._inject_failure,
            MAV_CMD_LAUNCH: self._launch,
            MAV_CMD_RESET: self._reset,
        }

    def on_COMMAND_LONG(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        req = CommandRequest(m.command, (m.param1, m.param2, m.param3, m.param4, m.param5, m.param6, m.param7),
                             None, False)
        return self._handle(req, inb, ctx)

    def on_COMMAND_INT(self, inb: Inbound, ctx: Context) -> list[Out]:
        m = inb.msg
        if not targets_us(m, ctx.sysid):
            return []
        req = CommandRequest(m.command, (m.param1, m.param2, m.param3, m.param4, float(m.x), float(m.y), m.z),
                             m.frame, True)
        return self._handle(req, inb, ctx)

    def on_SET_MODE(self, inb: Inbound, ctx: Context) -> list[Out]:
        """SET_MODE (#11), which QGC's PX4 plugin uses; acknowledged like ArduPilot does (command 11)."""
        m = inb.msg
        if m.target_system not in (0, ctx.sysid):
            return []
        if not m.base_mode & MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            out = Outcome(Result.DENIED, "SET_MODE: only custom (ArduCopter) modes are supported")
        else:
            out = ctx.commands.set_mode(m.custom_mode)
        return self._ack(MAV.MAVLINK_MSG_ID_SET_MODE, out, inb) + self._explain(out)

    def _handle(self, req: CommandRequest, inb: Inbound, ctx: Context) -> list[Out]:
        source = (inb.src_system, inb.src_component)
        key = (req.command, req.p, req.frame, req.is_int)
        last = self._last.get(source)
        if last is not None and last[0] == key and ctx.link_us - last[2] < DUPLICATE_WINDOW_US:
            self.duplicates += 1
            return self._ack(req.command, Outcome(Result(last[1])), inb)
        handler = self._table.get(req.command)
        extra: list[Out]
        if handler is None:
            outcome, extra = Outcome(Result.UNSUPPORTED, ""), []
        else:
            outcome, extra = handler(req, inb, ctx)
            self.executed += 1
        self._last[source] = (key, int(outcome.result), ctx.link_us)
        return self._ack(req.command, outcome, inb) + extra + self._explain(outcome)

    @staticmethod
    def _ack(command: int, outcome: Outcome, inb: Inbound) -> list[Out]:
        ack = MAV.MAVLink_command_ack_message(command, int(outcome.result), 0, 0, inb.src_system,
                                              inb.src_component)
        return [Out(ack, REPLY)]

    @staticmethod
    def _explain(outcome: Outcome) -> list[Out]:
        if outcome.ok or not outcome.reason:
            return []
        return say(Severity.WARNING, outcome.reason)

    @staticmethod
    def _mode(mode: ModeId):
        def handler(r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
            return ctx.commands.set_mode(mode), []
        return handler

    def _arm_disarm(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        ap = ctx.commands
        force = r.p[1] in FORCE_MAGIC
        if r.p[0] == 1.0:
            return ap.arm(force), []
        if r.p[0] == 0.0:
            return ap.disarm(force), []
        # ArduCopter: UNSUPPORTED for any other param1.
        return Outcome(Result.UNSUPPORTED, f"arm/disarm: param1 must be 0 or 1, got {r.p[0]}"), []

    def _set_mode(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        base, custom = r.p[0], r.p[1]
        if not (math.isfinite(base) and math.isfinite(custom)):
            return Outcome(Result.DENIED, "DO_SET_MODE: parameters not finite"), []
        if not int(base) & MAV.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return Outcome(Result.DENIED, "DO_SET_MODE: only custom (ArduCopter) modes are supported"), []
        if custom != int(custom):
            return Outcome(Result.DENIED, f"DO_SET_MODE: mode {custom} is not a whole number"), []
        out = ctx.commands.set_mode(int(custom))
        # ArduCopter answers FAILED for a mode it does not have ("No such mode").
        return (Outcome(Result.FAILED, out.reason) if out.result is Result.DENIED else out), []

    def _takeoff(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        veh = ctx.vehicle
        alt = r.p[6]
        if r.is_int and r.frame in AMSL_FRAMES and math.isfinite(alt):
            alt -= veh.local.home.alt_m - veh.home_ned_m[2]
        if unset(alt):
            alt = max(ctx.params.get_si("PILOT_TKOFF_ALT"), MIN_TAKEOFF_ALT_M)
        return ctx.commands.takeoff(alt), []

    def _mission_start(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        first = r.p[0]
        if not math.isfinite(first) or first < 0:
            return Outcome(Result.DENIED, f"MISSION_START: bad first item {first}"), []
        return ctx.commands.start_mission(int(first) if first else None), []

    def _reposition(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        veh, cmd = ctx.vehicle, ctx.commands
        if r.is_int and r.frame not in AMSL_FRAMES | RELATIVE_FRAMES:
            return Outcome(Result.UNSUPPORTED_FRAME, f"DO_REPOSITION: frame {r.frame} not supported"), []
        lat, lon = r.lat_lon_deg()
        pos = veh.state.pos_ned_m
        if (math.isnan(lat) or math.isnan(lon) or (lat == 0.0 and lon == 0.0)
                or (r.is_int and abs(r.p[4]) >= 2**31 - 1)):
            n, e = pos[0], pos[1]
        elif not (math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90 and abs(lon) <= 180):
            return Outcome(Result.DENIED, f"DO_REPOSITION: bad position {lat}, {lon}"), []
        else:
            n, e, _ = veh.local.geodetic_to_ned(GeoPoint(lat, lon, veh.local.home.alt_m))
        alt = r.p[6]
        if math.isnan(alt):
            down = pos[2]
        elif not math.isfinite(alt):
            return Outcome(Result.DENIED, "DO_REPOSITION: altitude not finite"), []
        elif r.frame in RELATIVE_FRAMES:
            down = veh.home_ned_m[2] - alt
        else:
            down = -(alt - veh.local.home.alt_m)
        change_mode = math.isfinite(r.p[1]) and int(r.p[1]) & 1  # MAV_DO_REPOSITION_FLAGS_CHANGE_MODE
        if change_mode:
            out = cmd.set_mode(ModeId.GUIDED)
            if not out.ok:
                return out, []
        speed = r.p[0] if math.isfinite(r.p[0]) and r.p[0] > 0 else None
        yaw = math.radians(r.p[3]) if math.isfinite(r.p[3]) else None
        return cmd.goto((n, e, down), speed, yaw), []

    def _change_speed(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        speed = r.p[1]
        if math.isfinite(speed) and speed < 0:
            # -1 (and ArduCopter takes only that): no change; any other negative speed is DENIED.
            return Outcome(Result.ACCEPTED if speed == -1.0 else Result.DENIED,
                           "" if speed == -1.0 else f"DO_CHANGE_SPEED: {speed:g} m/s"), []
        if not ctx.vehicle.armed:
            return Outcome(Result.FAILED, "DO_CHANGE_SPEED: not armed"), []   # as ArduCopter
        return ctx.commands.set_nav_speed(speed), []

    def _set_home(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        veh = ctx.vehicle
        if r.p[0] == 1.0:
            p = veh.state.pos_ned_m
            target = (p[0], p[1], 0.0)
        else:
            lat, lon = r.lat_lon_deg()
            alt = r.p[6]
            if not all(math.isfinite(v) for v in (lat, lon, alt)) or abs(lat) > 90 or abs(lon) > 180:
                return Outcome(Result.DENIED, "DO_SET_HOME: position not valid"), []
            target = veh.local.geodetic_to_ned(GeoPoint(lat, lon, alt))
        dist = math.sqrt(sum(c * c for c in target))
        if dist > HOME_MAX_DISTANCE_M:
            return Outcome(Result.DENIED, f"DO_SET_HOME: {dist / 1000:.0f} km from the origin "
                                          f"(at most {HOME_MAX_DISTANCE_M / 1000:.0f} km)"), []
        out = ctx.commands.set_home(target)
        extra = [Out(m) for m in self.telemetry.encode(MAV.MAVLINK_MSG_ID_HOME_POSITION, ctx) or []]
        return out, extra

    def _request(self, msg_id: int):
        def handler(r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
            msgs = self.telemetry.encode(msg_id, ctx)
            return Outcome(Result.ACCEPTED), [Out(m, REPLY) for m in msgs or []]
        return handler

    def _request_message(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        msg_id = r.p[0]
        if not math.isfinite(msg_id) or msg_id != int(msg_id) or msg_id < 0:
            return Outcome(Result.DENIED, f"REQUEST_MESSAGE: bad message id {msg_id}"), []
        if int(msg_id) == MSG_ID_AVAILABLE_MODES:
            index = int(r.p[1]) if math.isfinite(r.p[1]) else -1
            msgs = available_modes(index)
            if not msgs:
                return Outcome(Result.DENIED, f"AVAILABLE_MODES: no mode {r.p[1]:g}"), []
            return Outcome(Result.ACCEPTED), [Out(m, REPLY) for m in msgs]
        msgs = self.telemetry.encode(int(msg_id), ctx)
        if msgs is None:
            # ArduCopter: FAILED ("No ap_message for mavlink id"), COMPONENT_METADATA and _INFORMATION too.
            return Outcome(Result.FAILED), []
        return Outcome(Result.ACCEPTED), [Out(m, REPLY) for m in msgs]

    def _set_interval(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        msg_id, interval = r.p[0], r.p[1]
        if not (math.isfinite(msg_id) and math.isfinite(interval)) or msg_id != int(msg_id):
            return Outcome(Result.DENIED, "SET_MESSAGE_INTERVAL: parameters not valid"), []
        if not self.telemetry.set_interval(inb.link, int(msg_id), interval):
            return Outcome(Result.DENIED), []   # ArduCopter, for a message it does not send
        return Outcome(Result.ACCEPTED), []

    def _get_interval(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        msg_id = r.p[0]
        if not math.isfinite(msg_id) or msg_id != int(msg_id):
            return Outcome(Result.DENIED, "GET_MESSAGE_INTERVAL: bad message id"), []
        interval = self.telemetry.interval(inb.link, int(msg_id))
        if interval is None:
            return Outcome(Result.UNSUPPORTED), []
        return Outcome(Result.ACCEPTED), [Out(MAV.MAVLink_message_interval_message(int(msg_id), interval), REPLY)]

    def _set_mission_current(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        seq = r.p[0]
        if not math.isfinite(seq) or seq != int(seq):
            return Outcome(Result.DENIED, f"bad mission item {seq}"), []
        return ctx.commands.set_mission_current(int(seq)), []

    def _condition_yaw(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        direction = int(r.p[2]) if math.isfinite(r.p[2]) else 0
        if r.p[3] not in (0.0, 1.0):
            return Outcome(Result.FAILED, f"CONDITION_YAW: param4 must be 0 (absolute) or 1 (relative), "
                                          f"got {r.p[3]}"), []
        return ctx.commands.condition_yaw(r.p[0], r.p[1], direction, r.p[3] == 1.0), []

    def _roi_location(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        lat, lon = r.lat_lon_deg()
        alt = r.p[6]
        if r.command == MAV.MAV_CMD_DO_SET_ROI and r.p[0] == 0 and lat == 0 and lon == 0:
            return ctx.commands.set_roi(None), []  # ROI mode "none"
        if not (math.isfinite(lat) and math.isfinite(lon) and math.isfinite(alt)) or abs(lat) > 90 \
                or abs(lon) > 180 or (lat == 0 and lon == 0):
            return Outcome(Result.DENIED, f"DO_SET_ROI: bad location {lat}, {lon}, {alt}"), []
        veh = ctx.vehicle
        n, e, _ = veh.local.geodetic_to_ned(GeoPoint(lat, lon, veh.local.home.alt_m))
        if math.hypot(n, e) > HOME_MAX_DISTANCE_M:
            return Outcome(Result.DENIED, "DO_SET_ROI: location too far away"), []
        down = -(alt - veh.local.home.alt_m) if r.is_int and r.frame in AMSL_FRAMES else veh.home_ned_m[2] - alt
        return ctx.commands.set_roi((n, e, down)), []

    def _set_servo(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        if not (math.isfinite(r.p[0]) and r.p[0] == int(r.p[0])):
            return Outcome(Result.DENIED, f"DO_SET_SERVO: bad channel {r.p[0]}"), []
        out = ctx.commands.set_servo(int(r.p[0]), r.p[1])
        return (Outcome(Result.FAILED, out.reason) if out.result is Result.DENIED else out), []  # as ArduCopter

    def _set_relay(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        if not (math.isfinite(r.p[0]) and r.p[0] == int(r.p[0])) or r.p[1] not in (0.0, 1.0):
            return Outcome(Result.DENIED, f"DO_SET_RELAY: relay {r.p[0]}, setting {r.p[1]}"), []
        return ctx.commands.set_relay(int(r.p[0]), r.p[1] == 1.0), []

    def _motor_test(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        p = r.p
        if not all(math.isfinite(v) for v in p[:5]):
            return Outcome(Result.DENIED, "DO_MOTOR_TEST: parameters not finite"), []
        return ctx.commands.motor_test(int(p[0]), int(p[1]), p[2], p[3], int(p[4]) if p[4] > 0 else 1), []

    def _fence_enable(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        if not (math.isfinite(r.p[0]) and r.p[0] == int(r.p[0])):
            return Outcome(Result.DENIED, f"DO_FENCE_ENABLE: bad value {r.p[0]}"), []
        return ctx.commands.fence_enable(int(r.p[0])), []

    def _inject_failure(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        """MAV_CMD_INJECT_FAILURE onto the SIM_* fault parameters it maps to (see :func:`failure_params`)."""
        unit, kind, instance = r.p[0], r.p[1], r.p[2]
        if not all(math.isfinite(v) and v == int(v) for v in (unit, kind, instance)):
            return Outcome(Result.DENIED, "INJECT_FAILURE: unit, type and instance must be integers"), []
        changes = failure_params(int(unit), int(kind), int(instance), int(ctx.params.get("SIM_ENGINE_FAIL")))
        if isinstance(changes, str):
            return Outcome(Result.UNSUPPORTED, f"INJECT_FAILURE: {changes}"), []
        for name, value in changes.items():
            ctx.params.set(name, value)
        text = "Failure injected: " + ", ".join(f"{n}={v:g}" for n, v in changes.items())
        return Outcome(Result.ACCEPTED), say(MAV.MAV_SEVERITY_WARNING, text)

    def _launch(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        overrides = launch_overrides(r.p[1], r.p[2], r.p[3], r.p[4])
        outcome = ctx.launcher.launch(r.p[0], **overrides)
        if outcome.accepted:
            return Outcome(Result.ACCEPTED), []
        temporary = outcome.refusal is not None and outcome.refusal.temporary
        # The simulation already said why on STATUSTEXT ("Launch refused: ...").
        return Outcome(Result.TEMPORARILY_REJECTED if temporary else Result.DENIED), []

    def _reset(self, r: CommandRequest, inb: Inbound, ctx: Context) -> tuple[Outcome, list[Out]]:
        code = r.p[0]
        if not math.isfinite(code) or int(code) not in RESET_SCENARIOS or code != int(code):
            return Outcome(Result.DENIED, f"reset: unknown scenario code {code} (0 current, 1 ground, "
                                          "2 hover50)"), []
        ctx.launcher.reset(RESET_SCENARIOS[int(code)])
        ctx.events.status(f"Reset to scenario {ctx.launcher.scenario_name}", Severity.NOTICE)
        return Outcome(Result.ACCEPTED), []
