"""The socket-free simulation: one timeline, one vehicle, stepped by its owner.

A :class:`Simulation` owns the physical state and the simulated time (integer
µs).  A script, a test or the MAVLink runner calls :meth:`Simulation.step`;
nothing here sleeps, reads the wall clock or opens a socket, so a batch of
thousands of launches is a loop (or a process pool) over this class.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import Callable, Sequence

from sitl.physics.energy import Energy, mechanical_energy
from sitl.physics.launch import (
    LaunchSettings, RecoilForce, Refusal, check_launch, resolve_settings, separate,
)
from sitl.physics.model import QuadModel, StepStatus, VehicleState, step
from sitl.physics.params import VehicleParams
from sitl.physics.rocket import RocketState, rocket_step
from sitl.runtime.launch_report import LaunchMonitor, LaunchReport


class SimulationStatus(enum.Enum):
    """Whether the run can go on."""

    RUNNING = "running"
    DIVERGED = "diverged"


@dataclass(frozen=True, slots=True)
class LaunchOutcome:
    """The answer to a launch request: a report if it happened, a refusal if not."""

    accepted: bool
    refusal: Refusal | None = None
    report: LaunchReport | None = None


@dataclass(frozen=True, slots=True)
class Touchdown:
    """The vehicle reached the ground."""

    t_us: int
    speed_mps: float
    crashed: bool


class Simulation:
    """Physics on one simulated timeline.

    Parameters
    ----------
    vehicle:
        The vehicle's physics (see :func:`sitl.config.load_vehicle`).
    physics_rate_hz:
        Integration rate; the step is ``1e6 // physics_rate_hz`` µs (1 kHz default).
    initial_state:
        Where to start; default on the ground at home, rotors stopped.
    rocket_loaded:
        Whether the rocket is on its launcher at start.
    """

    def __init__(self, vehicle: VehicleParams, *, physics_rate_hz: float = 1000.0,
                 initial_state: VehicleState | None = None, rocket_loaded: bool = True) -> None:
        if not 50.0 <= physics_rate_hz <= 100000.0:
            raise ValueError(f"physics rate must be 50..100000 Hz, got {physics_rate_hz}")
        self.vehicle = vehicle
        self.dt_us = int(round(1e6 / physics_rate_hz))
        self._initial = initial_state or VehicleState(landed=True)
        self._initial_rocket = rocket_loaded
        self.t_us = 0
        self.reset()

    # --- state -------------------------------------------------------------------

    def reset(self, state: VehicleState | None = None, rocket_loaded: bool | None = None) -> None:
        """Return to the initial state (or ``state``); simulated time keeps running."""
        self.rocket_loaded = self._initial_rocket if rocket_loaded is None else rocket_loaded
        self.model = QuadModel.create(self.vehicle, self.rocket_loaded)
        self.state = state or self._initial
        self.throttle: tuple[float, ...] = (0.0, 0.0, 0.0, 0.0)
        self.status = SimulationStatus.RUNNING
        self.status_reason = ""
        self.last_touchdown: Touchdown | None = None
        #: whether the motors may spin and a launch is allowed (the autopilot owns it when present)
        self.armed = False
        self.rocket: RocketState | None = None
        self.launch_monitor: LaunchMonitor | None = None
        self._recoil: RecoilForce | None = None
        self._recoil_end_us = 0
        self._hold_throttle: tuple[float, ...] | None = None
        self._hold_end_us = 0

    @property
    def t_s(self) -> float:
        """Simulated time in seconds."""
        return self.t_us * 1e-6

    def energy(self) -> Energy:
        """Mechanical energy of the vehicle (potential from home)."""
        s, m = self.state, self.model
        return mechanical_energy(m.mass.mass_kg, m.mass.inertia_kgm2, self.vehicle.gravity_mps2,
                                 s.pos_ned_m, s.vel_ned_mps, s.omega_frd_radps)

    def set_throttle(self, throttle: Sequence[float]) -> None:
        """Motor throttles (4 values, 0..1) held until changed."""
        if len(throttle) != 4:
            raise ValueError(f"need 4 throttles, got {len(throttle)}")
        self.throttle = tuple(float(t) for t in throttle)

    # --- the launch ----------------------------------------------------------------

    def launch_settings(self, model: str | None = None, recoil_fraction: float | None = None,
                        pulse_duration_s: float | None = None,
                        thesis_window_s: float | None = None) -> LaunchSettings | Refusal:
        """The vehicle's recoil settings with per-launch overrides (None = default)."""
        return resolve_settings(self.vehicle.launcher, model, recoil_fraction, pulse_duration_s,
                                thesis_window_s)

    def check_launch(self, rocket_speed_mps: float, settings: LaunchSettings) -> Refusal | None:
        """Physical interlocks for a launch now (None: it may go ahead)."""
        return check_launch(rocket_speed_mps, settings, self.state, self.rocket_loaded, self.armed,
                            self.vehicle)

    def launch(self, rocket_speed_mps: float, *, model: str | None = None,
               recoil_fraction: float | None = None, pulse_duration_s: float | None = None,
               thesis_window_s: float | None = None) -> LaunchOutcome:
        """Launch the rocket at ``rocket_speed_mps`` relative to the launcher.

        Refused (state unchanged) when :meth:`check_launch` says so.  Otherwise the
        rocket separates now and :attr:`launch_monitor` starts its report.
        """
        settings = self.launch_settings(model, recoil_fraction, pulse_duration_s, thesis_window_s)
        if isinstance(settings, Refusal):
            return LaunchOutcome(False, settings)
        refusal = self.check_launch(rocket_speed_mps, settings)
        if refusal is not None:
            return LaunchOutcome(False, refusal)
        before = self.state
        sep = separate(before, rocket_speed_mps, settings, self.vehicle, self.dt_us)
        self.rocket_loaded = False
        self.model = QuadModel.create(self.vehicle, rocket_loaded=False)
        self.state = sep.quad
        self.rocket = sep.rocket
        self._recoil = sep.recoil
        self._recoil_end_us = self.t_us + (sep.recoil.duration_us if sep.recoil else 0)
        self._hold_throttle = sep.hold_throttle
        self._hold_end_us = self.t_us + sep.hold_us
        self.launch_monitor = LaunchMonitor(self.t_us, rocket_speed_mps, before, sep)
        return LaunchOutcome(True, None, self.launch_monitor.report)

    @property
    def open_loop(self) -> bool:
        """True while a launch holds the motors open-loop (the thesis model's window)."""
        return self._hold_throttle is not None and self.t_us < self._hold_end_us

    # --- time ----------------------------------------------------------------------

    def step(self, n: int = 1) -> bool:
        """Advance ``n`` physics steps; False (and no motion) once the run has diverged."""
        dt_s = self.dt_us * 1e-6
        for _ in range(n):
            if self.status is not SimulationStatus.RUNNING:
                return False
            throttle = self._hold_throttle if self.open_loop else self.throttle
            external = None
            if self._recoil is not None and self.t_us < self._recoil_end_us:
                # The last step of a pulse may be partial: scale the force to the overlap.
                frac = min(1.0, (self._recoil_end_us - self.t_us) / self.dt_us)
                external = self._recoil.wrench(self.state.q_wxyz, frac)
            result = step(self.state, throttle, dt_s, self.model, external)
            if result.status is StepStatus.NONFINITE:
                self.status = SimulationStatus.DIVERGED
                self.status_reason = (f"physics diverged at t = {self.t_s:.3f} s (non-finite state); "
                                      "the last finite state is kept")
                return False
            self.state = result.state
            self.t_us += self.dt_us
            if result.touchdown_speed_mps is not None:
                self.last_touchdown = Touchdown(self.t_us, result.touchdown_speed_mps,
                                                result.touchdown_speed_mps > self.vehicle.crash_speed_mps)
            if self.rocket is not None and self.rocket.in_flight:
                v = self.vehicle
                self.rocket = rocket_step(self.rocket, dt_s, v.rocket.mass_kg, v.rocket.drag_area_m2,
                                          v.air_density_kgm3, v.gravity_mps2)
            if self.launch_monitor is not None and not self.launch_monitor.report.complete:
                self.launch_monitor.update(self.t_us, self.state, self.rocket,
                                           result.touchdown_speed_mps, self.vehicle.crash_speed_mps)
        return True

    def run_for(self, seconds: float) -> bool:
        """Advance by ``seconds`` of simulated time (rounded to whole steps)."""
        return self.step(max(0, int(round(seconds * 1e6 / self.dt_us))))

    def run_until(self, done: Callable[["Simulation"], bool], timeout_s: float) -> bool:
        """Step until ``done(self)`` or ``timeout_s`` simulated seconds; True if done."""
        end = self.t_us + int(timeout_s * 1e6)
        while self.t_us < end:
            if done(self):
                return True
            if not self.step():
                return False
        return done(self)
