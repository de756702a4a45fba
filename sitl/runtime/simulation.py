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
from sitl.physics.model import QuadModel, StepStatus, VehicleState, step
from sitl.physics.params import VehicleParams


class SimulationStatus(enum.Enum):
    """Whether the run can go on."""

    RUNNING = "running"
    DIVERGED = "diverged"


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

    # --- time ----------------------------------------------------------------------

    def step(self, n: int = 1) -> bool:
        """Advance ``n`` physics steps; False (and no motion) once the run has diverged."""
        dt_s = self.dt_us * 1e-6
        for _ in range(n):
            if self.status is not SimulationStatus.RUNNING:
                return False
            result = step(self.state, self.throttle, dt_s, self.model)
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
