"""The study's experiments run through the MAVLink link against a live simulator.

:class:`LaunchProbe` evaluates one launch: reset to ``hover50``
(``MAV_CMD_USER_2``), launch at ``v`` (``MAV_CMD_USER_1``), then read the
quadcopter's response from telemetry: the simulator's truth sent with the
launch (SIM_STATE), the state stream and the launch report (NAMED_VALUE_FLOAT
``LR_*``, made from the truth).  The bisection of :mod:`sitl.analysis.bisection`
then runs on it exactly as on the closed form.

The probe measures the physics, not the vehicle's estimate of it: while it runs,
the vehicle flies on the truth (``AHRS_EKF_TYPE`` 10, restored afterwards; see
:func:`on_truth`), so the streamed LOCAL_POSITION_NED is the truth as well.

Functions (``FUNCTIONS``):

``velocity``      f = horizontal velocity along the launch axis just after the
                  launch (the study's Eq. 64: 0.87 v_q0, here cos 30° v_q0);
``acceleration``  f = horizontal acceleration along the launch axis just after
                  the launch, from the true specific force and attitude
                  (a = R f + g; the study's Eq. 65);
``min-velocity``  f = +1 if the simulator accepts the launch, -1 if it refuses
                  (the sign change is the minimum launch velocity);
``recoil-speed``  f = the largest horizontal speed in the first second after
                  the launch (100 Hz LOCAL_POSITION_NED) minus ``target``;
``altitude-loss`` f = the launch report's altitude loss minus ``target``.

Undefined values (a refused launch) are None, as the study's complex numbers.
"""

from __future__ import annotations

import logging
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Iterator

from sitl.core.frames import body_to_ned
from sitl.mavlink.client import ClientError, VehicleClient
from sitl.mavlink.dialect import MAV
from sitl.physics import recoil

log = logging.getLogger(__name__)

FUNCTIONS = ("velocity", "acceleration", "min-velocity", "recoil-speed", "altitude-loss")
SCENARIO_HOVER50 = 2
G = 9.81
EKF_TYPE_TRUTH = 10


@contextmanager
def on_truth(client: VehicleClient) -> Iterator[None]:
    """Let the vehicle fly on the simulator's truth (``AHRS_EKF_TYPE`` 10) inside the block.

    A study measures the physics; the estimate's errors are not part of it (the
    thesis assumes the state is known).  The old value is put back afterwards.
    """
    old = client.param_get("AHRS_EKF_TYPE")
    if old != EKF_TYPE_TRUTH:
        client.param_set("AHRS_EKF_TYPE", EKF_TYPE_TRUTH)
    try:
        yield
    finally:
        if old != EKF_TYPE_TRUTH:
            try:
                client.param_set("AHRS_EKF_TYPE", old)
            except ClientError as exc:  # the link may be gone: the simulator's own value stays
                log.warning("could not restore AHRS_EKF_TYPE %g: %s", old, exc)


@dataclass
class LaunchResponse:
    """What the telemetry said about one launch."""

    accepted: bool
    result: int
    t_launch_ms: int | None = None
    velocity_along_mps: float | None = None
    accel_along_mps2: float | None = None
    report: dict[str, float] = field(default_factory=dict)
    max_speed_1s_mps: float | None = None


class LaunchProbe:
    """Launches on a live simulator and measures the response (see the module docstring)."""

    def __init__(self, client: VehicleClient, function: str, model: str = "thesis", target: float = 0.0,
                 timeout_s: float = 30.0, recoil_fraction: float = 0.0, window_s: float = 0.0) -> None:
        if function not in FUNCTIONS:
            raise ValueError(f"function must be one of {FUNCTIONS}")
        self.client = client
        self.function = function
        self.model_code = recoil.code_of(model)
        self.target = target
        self.timeout_s = timeout_s
        self.recoil_fraction = recoil_fraction
        self.window_s = window_s
        self.evaluations = 0
        self._last_launch_ms = -1
        if function == "recoil-speed":
            # Sample the recoil at 100 Hz instead of the default 10 Hz.
            client.command(MAV.MAV_CMD_SET_MESSAGE_INTERVAL, MAV.MAVLINK_MSG_ID_LOCAL_POSITION_NED, 10000)

    def launch(self, v: float) -> LaunchResponse:
        """Reset to hover50, launch at ``v`` and read what follows."""
        c = self.client
        self.evaluations += 1
        if c.reset(SCENARIO_HOVER50) != MAV.MAV_RESULT_ACCEPTED:
            raise ClientError("the simulator refused the scenario reset")
        result = c.launch(v, self.model_code, self.recoil_fraction, 0.0, self.window_s)
        if result != MAV.MAV_RESULT_ACCEPTED:
            return LaunchResponse(False, result)
        resp = LaunchResponse(True, result)
        t, burst = self._collect_launch()
        resp.t_launch_ms = t
        if self.function in ("velocity", "acceleration"):
            self._use_burst(resp, burst)
        elif self.function == "recoil-speed":
            resp.max_speed_1s_mps = self._max_speed(t, 1000)
        elif self.function == "altitude-loss":
            resp.report = self._final_report(t)
        return resp

    def _collect_launch(self) -> tuple[int, Any]:
        """The launch time (from the report's LR_VR) and the truth at the launch (SIM_STATE).

        The launch burst ends with SIM_STATE and the report follows at once, so the
        SIM_STATE right before a new LR_VR is the launch's.
        """
        truth = None
        end = time.monotonic() + self.timeout_s
        while time.monotonic() < end:
            m = self.client.recv(["NAMED_VALUE_FLOAT", "SIM_STATE"], 1.0)
            if m is None:
                continue
            if m.get_type() == "SIM_STATE":
                truth = m
            elif m.name == "LR_VR" and m.time_boot_ms > self._last_launch_ms and truth is not None:
                self._last_launch_ms = m.time_boot_ms
                return m.time_boot_ms, truth
        raise ClientError("the launch report or the state at the launch did not arrive")

    @staticmethod
    def _use_burst(resp: LaunchResponse, truth: Any) -> None:
        """Velocity and acceleration along the launch axis from the truth at the launch."""
        yaw = truth.yaw
        resp.velocity_along_mps = truth.vn * math.cos(yaw) + truth.ve * math.sin(yaw)
        q = (truth.q1, truth.q2, truth.q3, truth.q4)
        a = body_to_ned(q, (truth.xacc, truth.yacc, truth.zacc))
        # Specific force: the horizontal part is the horizontal acceleration (gravity is vertical).
        resp.accel_along_mps2 = a[0] * math.cos(yaw) + a[1] * math.sin(yaw)

    def _max_speed(self, t: int, window_ms: int) -> float:
        best = 0.0
        end = time.monotonic() + self.timeout_s
        while time.monotonic() < end:
            m = self.client.recv("LOCAL_POSITION_NED", 1.0, lambda m: m.time_boot_ms >= t)
            if m is None:
                continue
            if m.time_boot_ms > t + window_ms:
                return best
            best = max(best, math.hypot(m.vx, m.vy))
        raise ClientError("telemetry stopped during the recoil")

    def _final_report(self, t: int) -> dict[str, float]:
        report: dict[str, float] = {}
        end = time.monotonic() + self.timeout_s
        while time.monotonic() < end:
            m = self.client.recv("NAMED_VALUE_FLOAT", 1.0,
                                 lambda m: m.name.startswith("LR_") and m.time_boot_ms >= t)
            if m is None:
                continue
            report[m.name] = m.value
            if m.name == "LR_DONE" and m.value == 1.0:
                return report
        raise ClientError("the launch report never completed")

    def __call__(self, v: float) -> float | None:
        """f(v) for the chosen function; None where undefined (a refused launch)."""
        r = self.launch(v)
        if self.function == "min-velocity":
            return 1.0 if r.accepted else -1.0
        if not r.accepted:
            return None
        if self.function == "velocity":
            return r.velocity_along_mps
        if self.function == "acceleration":
            return r.accel_along_mps2
        if self.function == "recoil-speed":
            return None if r.max_speed_1s_mps is None else r.max_speed_1s_mps - self.target
        return r.report.get("LR_ALTLOSS", math.nan) - self.target


def default_rule(function: str) -> str:
    """The study's rule for its two functions, the standard one otherwise."""
    return "thesis" if function in ("velocity", "acceleration") else "standard"
