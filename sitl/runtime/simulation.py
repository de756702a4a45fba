"""The socket-free simulation: one timeline, one vehicle, stepped by its owner.

A :class:`Simulation` owns the simulated time (integer µs), the physical state,
the rocket, the battery and the autopilot.  Each physics step (1 kHz) runs the
autopilot first when its 400 Hz tick is due (ticks fall on the 1 ms grid, so
they are 2 or 3 ms apart and the controller is given the true interval), then
integrates the physics.  A script, a test or the MAVLink runner calls
:meth:`Simulation.step`; nothing here sleeps, reads the wall clock or opens a
socket, so a batch of thousands of launches is a loop, or a process pool,
over this class.

``autopilot=False`` gives the bare physics: the motors hold whatever
:meth:`set_throttle` last said (open loop).
"""

from __future__ import annotations

import copy
import enum
import math
from dataclasses import dataclass, replace
from typing import Any, Callable, Sequence

import numpy as np

from sitl.autopilot.commander import Commander
from sitl.autopilot.autopilot import ALIASES as AUTOPILOT_ALIASES
from sitl.autopilot.autopilot import Autopilot
from sitl.autopilot.events import (
    EventQueue,
    LaunchEvent,
    LaunchReportComplete,
    RocketImpact,
    Severity,
)
from sitl.core.frames import Vec3, body_to_ned, cross, ned_to_body
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.core.params import ParamRegistry, ParamStore
from sitl.physics import atmosphere, kernel
from sitl.physics.battery import BatteryState, battery_update, rotor_shaft_power_w
from sitl.physics.energy import Energy, mechanical_energy
from sitl.physics.impact_prediction import ImpactPrediction, LaunchError, aim
from sitl.physics.launch_physics import (
    LaunchSettings,
    RecoilForce,
    Refusal,
    cato_separation,
    check_launch,
    check_launch_request,
    separate,
)
from sitl.physics.recoil.recoil_common import split_bodies
from sitl.physics.model import (
    ExternalWrench,
    QuadModel,
    StepResult,
    StepStatus,
    VehicleState,
    step,
    steps_in_flight,
)
from sitl.physics.vehicle_params import VehicleParams
from sitl.physics.rocket_ballistic import RocketState, coast, rocket_step
from sitl.physics.rocket_flight import RocketBody, free_step
from sitl.runtime import launch_faults, motor_faults, quiet, range_safety, sensor_suite
from sitl.runtime.launch_faults import FaultDraw, LaunchFaults
from sitl.runtime.launch_report import (
    MONITOR_PERIOD_US,
    ROCKET_PERIOD_US,
    LaunchMonitor,
    LaunchReport,
)
from sitl.runtime.launcher import Launcher
from sitl.runtime.scenarios import Scenario, make_scenario
from sitl.runtime.sensor_suite import SensorSuite
from sitl.runtime.touchdown import Touchdown, judge_touchdown
from sitl.runtime.world import World, world_params

BATTERY_PERIOD_US = 10_000
#: Pociūnai airfield near Kaunas (where the study was written): an open field.
DEFAULT_HOME = GeoPoint(54.648056, 24.061944, 46.0)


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
    #: what went wrong at ignition (SIM_LNCH_*: "misfire", "hang-fire", "cato", errors); "" for nothing
    fault: str = ""

    @property
    def reason(self) -> str:
        """Why the launch was refused ("" when it was not)."""
        return "" if self.refusal is None else self.refusal.reason




class Simulation:
    """Physics, autopilot and launch on one simulated timeline.

    Parameters
    ----------
    vehicle:
        The vehicle's physics (see :func:`sitl.config.load_vehicle`).
    scenario:
        ``"ground"`` (default) or ``"hover50"`` (see :mod:`sitl.runtime.scenarios`).
    home:
        Geodetic position of the NED origin.
    home_yaw_deg:
        Heading the scenarios start with (degrees from north).
    param_overrides:
        Parameters that differ from their defaults (e.g. the vehicle file's ``params:``),
        any owner's (autopilot, launcher).
    physics_rate_hz, control_rate_hz:
        1000 and 400 by default (the study's simulation rates).
    autopilot:
        False: bare physics driven by :meth:`set_throttle`.
    initial_state:
        Start here instead of the scenario's physical state (open-loop tests).
    seed:
        Seeds every random draw (turbulence, sensor noise): the same seed and
        inputs give the same run.  None: a fresh seed from the operating system
        (kept in :attr:`seed`, so a run can be repeated).
    """

    #: the battery's tick (µs): 100 Hz is plenty, its time constants are minutes
    battery_period_us = BATTERY_PERIOD_US

    def __init__(self, vehicle: VehicleParams, *, scenario: str = "ground",
                 home: GeoPoint = DEFAULT_HOME, home_yaw_deg: float = 0.0,
                 param_overrides: dict[str, float] | None = None,
                 physics_rate_hz: float = 1000.0, control_rate_hz: float = 400.0,
                 autopilot: bool = True, initial_state: VehicleState | None = None,
                 seed: int | None = None) -> None:
        if not 50.0 <= physics_rate_hz <= 100000.0:
            raise ValueError(f"physics rate must be 50..100000 Hz, got {physics_rate_hz}")
        if not 10.0 <= control_rate_hz <= physics_rate_hz:
            raise ValueError(f"control rate must be 10 Hz..physics rate, got {control_rate_hz}")
        self.vehicle = vehicle
        self.home = home
        self.dt_us = int(round(1e6 / physics_rate_hz))
        self.control_period_us = int(round(1e6 / control_rate_hz))
        self.home_yaw_deg = home_yaw_deg
        self.scenario = make_scenario(scenario, vehicle, home_yaw_deg)
        self._initial_state = initial_state
        self.events = EventQueue()
        self.seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0] >> 1) if seed is None else int(seed)
        #: the one random generator of the run; physics and sensors draw from it, nothing global
        self.rng = np.random.default_rng(self.seed)
        self.launcher = Launcher(vehicle.launcher)
        #: the simulator's own parameters (SIM_*): the world, the faults, the sensors
        self.sim_params = ParamStore(world_params(vehicle) + sensor_suite.PARAMS + launch_faults.PARAMS)
        self.world = World(self.sim_params, vehicle, self.rng)
        self.sensors = SensorSuite(self.sim_params, LocalFrame(home), self.rng)
        #: the launch faults' draws (SIM_LNCH_*), from a stream of their own
        self.faults = LaunchFaults(self.sim_params, self.seed)
        self.autopilot: Autopilot | None = Autopilot(vehicle, home, self.events) if autopilot else None
        #: the autopilot's command entry points (arm, set_mode, takeoff, ...); None without an autopilot
        self.commands: Commander | None = Commander(self.autopilot) if self.autopilot is not None else None
        owners = [("launcher", self.launcher.params), ("simulator", self.sim_params)]
        if self.autopilot is not None:
            owners.insert(0, ("autopilot", self.autopilot.params))
        #: every parameter a ground station sees, whoever owns it
        self.params = ParamRegistry(owners, AUTOPILOT_ALIASES if self.autopilot is not None else ())
        if param_overrides:
            self.params.apply(param_overrides, "vehicle params")
        #: fly the rocket with the vehicle, step by step (False: it waits where it left the launcher
        #: until :meth:`finish_rocket`, for a study that only wants its impact: nothing else sees it)
        self.fly_rocket_in_step = True
        #: predict each launch's impact at ignition (for its report's impact_sigma) even when nothing needs
        #: it: a motor-driven rocket's prediction costs about 90 ms, a ballistic one's 0.2 ms (always made)
        self.predict_launches = True
        #: run quiet flight's ticks in C (:mod:`sitl.runtime.quiet`; the same floats as in Python)
        self.batch_ticks = quiet.ENGINE == "c"
        #: the tick whose quiet batch the C loop declined (it runs in Python; -1: none)
        self.quiet_declined_us = -1
        self.t_us = 0
        self.reset()

    def reset(self, scenario: str | None = None) -> None:
        """Return to the scenario's initial state (optionally another scenario).

        Simulated time keeps running (time stamps on a link must never go back);
        the rocket is reloaded, the battery full, any launch forgotten.
        """
        if scenario is not None:
            self.scenario = make_scenario(scenario, self.vehicle, self.home_yaw_deg)
        sc: Scenario = self.scenario
        self.rocket_loaded = sc.rocket_loaded
        self.model = QuadModel.create(self.vehicle, self.rocket_loaded)
        self.state = self._initial_state or sc.state
        self.throttle: tuple[float, ...] = self.model.hover_throttles() if sc.armed else (0.0,) * 4
        self.status = SimulationStatus.RUNNING
        self.status_reason = ""
        self.last_touchdown: Touchdown | None = None
        #: the touchdown that was a crash, since the last reset (None: no crash)
        self.crash: Touchdown | None = None
        self.battery = BatteryState()
        self.rocket: RocketState | None = None
        self._rocket_t_us = 0
        self._rocket_body: RocketBody | None = None
        self._ignition_us = 0
        self._tube_exit_us: int | None = None
        self._tube_exit_speed = 0.0
        self._monitor_due_us = 0
        self.launch_monitor: LaunchMonitor | None = None
        self._recoil: RecoilForce | None = None
        self._recoil_start_us = self._recoil_end_us = 0
        self._hold_throttle: tuple[float, ...] | None = None
        self._hold_end_us = 0
        self._next_control_us = self.t_us
        self._last_battery_us = self.t_us
        self._next_battery_us = self.t_us
        self._armed_open_loop = sc.armed
        self._push: ExternalWrench | None = None
        #: a hang-fire's late ignition: (when, µs; the speed, the settings, the fault), None: none due
        self._hang_fire: tuple[int, float | None, LaunchSettings, FaultDraw] | None = None
        #: a stuck rocket's release: (when, µs; the settings, the fault, the vehicle with what is left of its motor)
        self._stuck_release: tuple[int, LaunchSettings, FaultDraw, VehicleParams] | None = None
        self._launch_error = LaunchError()
        #: the tube's muzzle's velocity when the rocket left it (NED, m/s)
        self._muzzle_vel: Vec3 = (0.0, 0.0, 0.0)
        self.launcher.reset()
        self.world.reset()
        self.sensors.reset()
        if self.autopilot is not None:
            self.autopilot.reset(self.state, armed=sc.armed, mode=sc.mode, rocket_loaded=sc.rocket_loaded)
            self.autopilot.now_us = self.t_us

    def restart(self, seed: int) -> None:
        """Begin a new run in this simulation, as a new ``Simulation(..., seed=seed)`` would begin it.

        Unlike :meth:`reset`, time starts again from 0 and the one generator is reseeded (the same
        object, which the world and the sensors share), so the run is the same, float for float, as
        a fresh simulation's with the same parameters: an in-process episode reset (the gym
        environments) that costs no construction.  Only for a simulation no link is watching:
        a link's time stamps must never go back.
        """
        self.seed = int(seed)
        self.rng.bit_generator.state = np.random.PCG64(self.seed).state  # what default_rng(seed) holds
        self.faults.reseed(self.seed)
        self.t_us = 0
        self.quiet_declined_us = -1
        self.events.clear()
        if self.autopilot is not None:
            self.autopilot.now_us = 0
            self.autopilot.offboard = None
        self.reset()

    @property
    def armed(self) -> bool:
        """Motors armed (the autopilot's flag, or a plain one without an autopilot)."""
        return self.autopilot.armed if self.autopilot is not None else self._armed_open_loop

    @armed.setter
    def armed(self, value: bool) -> None:
        if self.autopilot is not None:
            raise AttributeError("with an autopilot, arm and disarm through sim.autopilot")
        self._armed_open_loop = bool(value)

    @property
    def t_s(self) -> float:
        """Simulated time in seconds."""
        return self.t_us * 1e-6

    def energy(self) -> Energy:
        """Mechanical energy of the vehicle (potential from home)."""
        s, m = self.state, self.model
        return mechanical_energy(m.mass.mass_kg, m.mass.inertia_kgm2, self.vehicle.gravity_mps2,
                                 s.pos_ned_m, s.vel_ned_mps, s.omega_frd_radps)

    def specific_force_frd(self) -> tuple[float, float, float]:
        """What an accelerometer reads now: non-gravitational force / mass, body frame (m/s²)."""
        s, m = self.state, self.model
        if s.landed:
            # The ground pushes back: at rest the accelerometer reads -g along the vertical.
            return ned_to_body(s.q_wxyz, (0.0, 0.0, -self.vehicle.gravity_mps2))
        fx = fy = fz = 0.0
        if self._recoil is not None and self.t_us < self._recoil_end_us:
            fx, fy, fz = self._recoil.wrench(s.q_wxyz, 1.0, self.t_us - self._recoil_start_us).force_frd_n
        if self._push is not None:
            e = self._push.force_frd_n
            fx, fy, fz = fx + e[0], fy + e[1], fz + e[2]
        w = self.world.wind_ned_mps
        return kernel.specific_force(s.as_x13(), s.rotor_radps, (fx, fy, fz, 0.0, 0.0, 0.0, w[0], w[1], w[2]),
                                     m.constants)

    def set_throttle(self, throttle: Sequence[float]) -> None:
        """Motor throttles (4 values, 0..1) held until changed (without an autopilot)."""
        if len(throttle) != 4:
            raise ValueError(f"need 4 throttles, got {len(throttle)}")
        self.throttle = tuple(float(t) for t in throttle)

    def drain_events(self) -> list[Any]:
        """Take the pending events (the autopilot's and the simulation's), oldest first."""
        return self.events.drain()

    def launch_settings(self, model: str | None = None, recoil_fraction: float | None = None,
                        pulse_duration_s: float | None = None,
                        thesis_window_s: float | None = None) -> LaunchSettings | Refusal:
        """The launcher's recoil settings (LNCH_*) with per-launch overrides (None = default)."""
        return self.launcher.settings(model, recoil_fraction, pulse_duration_s, thesis_window_s)

    def launch(self, rocket_speed_mps: float, *, model: str | None = None,
               recoil_fraction: float | None = None, pulse_duration_s: float | None = None,
               thesis_window_s: float | None = None) -> LaunchOutcome:
        """Launch the rocket at ``rocket_speed_mps`` relative to the launcher.

        Refused, with the state unchanged, by the autopilot's interlocks (armed,
        airborne, ``LNCH_MIN_ALT``, mode, no launch in progress) or the physical
        ones (a finite positive velocity, a rocket, the thesis model's minimum).
        A rocket with a motor (``rocket.motor``) is fired by it with a velocity of
        0 or NaN (the ``tube`` model: its speed is the tube's result); a given
        velocity launches it impulsively (the momentum model if the vehicle's is the tube).
        """
        speed: float | None = rocket_speed_mps
        if self.vehicle.rocket.motor is not None:
            default = model if model is not None else self.launch_settings().model  # type: ignore[union-attr]  # no overrides: the launcher's own settings, never a Refusal
            if not math.isfinite(rocket_speed_mps) or rocket_speed_mps == 0.0:
                speed, model = None, "tube"
            elif default == "tube":
                model = "momentum"
        settings = self.launch_settings(model, recoil_fraction, pulse_duration_s, thesis_window_s)
        refusal = settings if isinstance(settings, Refusal) else None
        # Bad input first (permanent), then the vehicle's state (temporary), then physics.
        if refusal is None:
            refusal = check_launch_request(speed, self.rocket_loaded)
        if refusal is None and self.autopilot is not None:
            refusal = self.autopilot.launch_interlocks()
        if refusal is None:
            refusal = check_launch(speed, settings, self.state, self.rocket_loaded,  # type: ignore[arg-type]  # a Refusal of the settings set refusal: here it is LaunchSettings
                                   self.armed, self.vehicle)
        ap = self.autopilot
        prediction = self._launch_prediction(speed, settings) if refusal is None else None  # type: ignore[arg-type]  # no refusal: settings is LaunchSettings
        if refusal is None and ap is not None and self.range_check_on:
            refusal = range_safety.refusal(prediction, self.world.wind_ned_mps, ap.fence, ap.home_ned,
                                           self.launcher.params)
        if refusal is not None:
            # Range safety's reasons say "Launch: ..." (as a ground station shows them in one 50-character
            # STATUSTEXT); the others "Launch refused: ...".
            prefix = "Launch: " if refusal.code.startswith("range_") else "Launch refused: "
            self.events.status(prefix + refusal.reason, Severity.WARNING)
            return LaunchOutcome(False, refusal)
        fault = self.faults.draw()
        if self.autopilot is not None:
            self.autopilot.ignition(self.t_us)
        if fault.kind in ("misfire", "hang_fire"):
            # The launcher's break-wire does not break: the same report either way, for now.
            self.events.status("Launcher: ignition, but the rocket did not leave (no break-wire)", Severity.CRITICAL)
            if fault.kind == "misfire":
                return LaunchOutcome(True, None, None, fault.describe())
            self._hang_fire = (self.t_us + int(round(fault.delay_s * 1e6)), speed, settings, fault)  # type: ignore[assignment]  # no refusal: settings is LaunchSettings
            return LaunchOutcome(True, None, None, "hang-fire")   # its delay is not known at ignition
        return self._separate(speed, settings, fault, prediction)  # type: ignore[arg-type]  # no refusal: settings is LaunchSettings

    @property
    def range_check_on(self) -> bool:
        """Range safety checks each launch (``LNCH_RANGE_CHK`` 1, with an autopilot and its fence)."""
        return self.autopilot is not None and self.launcher.params.get_int("LNCH_RANGE_CHK") == 1

    def _launch_prediction(self, speed: float | None, settings: LaunchSettings) -> ImpactPrediction | None:
        """The prediction a launch's report keeps: always for a ballistic rocket (0.2 ms); for a motor-driven
        one (90 ms) when range safety needs it or :attr:`predict_launches` asks."""
        if self.range_check_on or self.predict_launches or self.vehicle.rocket.motor is None:
            return self.predict_impact(speed, settings)
        return None

    def predict_impact(self, speed_mps: float | None = None,
                       settings: LaunchSettings | None = None) -> ImpactPrediction | None:
        """Where the rocket would land if fired now at ``speed_mps`` (None: ``LNCH_VEL``, or its motor for
        a rocket that has one) with ``settings`` (None: the launcher's), from the autopilot's estimate (the
        truth without an autopilot), in the wind at the vehicle; None without a rocket (see
        :mod:`.range_safety`)."""
        if not self.rocket_loaded:
            return None
        if settings is None:
            resolved = self.launch_settings()
            if isinstance(resolved, Refusal):
                return None
            settings = resolved
        state = self.autopilot.state if self.autopilot is not None else self.state
        motor = self.vehicle.rocket.motor is not None
        # A rocket with a motor is fired by it (the tube model) when no speed is asked, as fire_launcher does.
        speed = (None if motor else self.launcher.velocity_mps) if speed_mps is None else speed_mps
        tube = settings if settings.model == "tube" else replace(settings, model="tube")
        return range_safety.predict(state, speed, settings, self.vehicle, self.dt_us, self.world.wind_ned_mps,
                                    range_safety.uncertainty(self.launcher.params), lambda: self._tube_rollout(tube))

    def _tube_rollout(self, settings: LaunchSettings) -> range_safety.TubeExit | None:
        """A motor-driven rocket's tube phase flown in a copy of this simulation (this one unchanged).
        About 90 ms for a J360 (the copy, the tube's load, the ticks to the exit)."""
        return copy.deepcopy(self).fly_tube_phase(settings)

    def fly_tube_phase(self, settings: LaunchSettings) -> range_safety.TubeExit | None:
        """Light the motor now and fly to the rocket's exit from the tube: the rocket at the muzzle, the
        muzzle's velocity and the exit's time after ignition; None if it cannot leave.  It changes this
        simulation (no events or faults count): the impact prediction calls it on a copy."""
        self.fly_rocket_in_step = False
        try:
            self._separate(None, settings, FaultDraw("ok"), None)
        except ValueError:   # the motor cannot push the rocket out of the tube
            return None
        exit_us = self._tube_exit_us
        if exit_us is None:
            return None
        self.step(-(-(exit_us - self.t_us) // self.dt_us))
        if self.rocket is None:
            return None
        return self.rocket, self._muzzle_vel, (self._rocket_t_us - self._ignition_us) * 1e-6

    def _separate(self, speed: float | None, settings: LaunchSettings, fault: FaultDraw,
                  prediction: ImpactPrediction | None, vehicle: VehicleParams | None = None) -> LaunchOutcome:
        """The rocket leaves now (or bursts: a CATO; or sticks in its tube), with the fault's errors.
        ``vehicle``: the vehicle with what is left of its motor (a stuck rocket let go)."""
        before = self.state
        vehicle = vehicle or motor_faults.launch_vehicle(self.vehicle, fault)
        tube = settings.model == "tube"
        if tube and fault.stuck_s is not None:
            return self._stick(settings, fault, vehicle)
        if fault.kind == "cato":
            sep = cato_separation(before, self.faults.params.get("SIM_LNCH_CATO_I"), self.vehicle, self.dt_us)
        else:
            try:
                sep = separate(before, speed, settings, vehicle, self.dt_us)
            except ValueError:
                if not tube:
                    raise
                # the motor stopped with the rocket still in the tube (a short burn): it is stuck there
                return self._stick(settings, replace(fault, stuck_s=0.0), vehicle)
            if sep.rocket is not None and not sep.tube_exit_us:
                sep = replace(sep, rocket=aim(sep.rocket, split_bodies(before, self.vehicle).rocket_vel_ned_mps,
                                              fault.error))
        self._launch_error = fault.error
        if speed is None:
            speed = sep.tube_exit_speed_mps
        self.rocket_loaded = False
        self.model = QuadModel.create(self.vehicle, rocket_loaded=False)
        self.state = sep.quad
        # No rocket flies yet from the tube (it leaves at the exit, _rocket_exit), nor ever from a CATO.
        self.rocket = None if fault.kind == "cato" or sep.tube_exit_us else sep.rocket
        self._rocket_t_us = self.t_us
        # A motor-driven rocket: in the tube until its exit, then under thrust (see _rocket_exit).
        self._rocket_body = motor_faults.flight_body(vehicle, fault) if sep.tube_exit_us else None
        self._ignition_us = self.t_us
        self._tube_exit_us = self.t_us + sep.tube_exit_us if sep.tube_exit_us else None
        self._tube_exit_speed = sep.tube_exit_speed_mps
        self._monitor_due_us = self.t_us
        self._recoil = sep.recoil
        self._recoil_start_us = self.t_us
        self._recoil_end_us = self.t_us + (sep.recoil.duration_us if sep.recoil else 0)
        self._hold_throttle = sep.hold_throttle
        self._hold_end_us = self.t_us + sep.hold_us
        self.launch_monitor = LaunchMonitor(self.t_us, speed, before, sep, prediction, fault.describe())
        # The IMU at the launch instant: what telemetry stamped with the launch shows.
        self.sensors.resample_imu(self.t_us, self.state, self.specific_force_frd(), self.throttle)
        if self.autopilot is not None:
            jumped = sep.quad.q_wxyz != before.q_wxyz or sep.quad.vel_ned_mps != before.vel_ned_mps
            self.autopilot.begin_launch(self.t_us, before.pos_ned_m, sep.hold_us,
                                        (before, sep.quad) if jumped else None)
        report = self.launch_monitor.report
        if fault.kind == "cato":
            self.events.status(f"Launch: CATO, the motor burst ({self.faults.params.get('SIM_LNCH_CATO_I'):g} N.s "
                               "on the airframe, no rocket flight)", Severity.CRITICAL)
            self.events.append(LaunchEvent(report))
            return LaunchOutcome(True, None, report, fault.describe())
        self.events.status(f"Launch: rocket away at {speed:.2f} m/s ({sep.settings.model})"
                           + (f", leaving the tube after {sep.tube_exit_us / 1000:.0f} ms" if sep.tube_exit_us else ""),
                           Severity.NOTICE)
        self.events.append(LaunchEvent(report))
        return LaunchOutcome(True, None, report, fault.describe())

    def fire_launcher(self, source: str) -> LaunchOutcome:
        """The launcher's trigger (a servo output or relay) fired: the motor, or a launch at ``LNCH_VEL``.

        A rocket with a motor is ignited (its speed is the tube's result); without one the
        launch is impulsive at ``LNCH_VEL`` with the launcher's settings.
        """
        motor = self.vehicle.rocket.motor is not None
        how = "the motor ignited" if motor else f"{self.launcher.velocity_mps:g} m/s"
        self.events.status(f"Launcher fired from {source}: {how}")
        return self.launch(0.0 if motor else self.launcher.velocity_mps)

    @property
    def ignition_pending(self) -> bool:
        """The rocket has yet to leave, or has yet to stop pushing: a hang-fire's late ignition is due, or
        a stuck rocket's release, or its motor still pushes the vehicle."""
        return (self._hang_fire is not None or self._stuck_release is not None
                or (self.launch_monitor is None and self._recoil is not None and self.t_us < self._recoil_end_us))

    @property
    def open_loop(self) -> bool:
        """True while a launch holds the motors open-loop (the thesis model's window)."""
        return self._hold_throttle is not None and self.t_us < self._hold_end_us

    def _control_tick(self) -> None:
        ap = self.autopilot
        assert ap is not None
        readings = self.sensors.sample(self.t_us, self.state, self.specific_force_frd(), self.throttle)
        throttle = ap.update(self.t_us, self.state, self.battery, readings)
        if throttle is not None:
            self.throttle = throttle
        if ap.pending_launch is not None:
            req = ap.pending_launch
            ap.pending_launch = None
            out = self.launch(req.rocket_speed_mps, **req.overrides)
            if not out.accepted:
                ap.launch_failed(f"mission launch item {req.seq} refused ({out.reason})")
        if self.launcher.triggered(ap.outputs.servo_us, ap.outputs.relays):
            self.fire_launcher("its output")
        if self.t_us >= self._next_battery_us:
            self._battery_tick()

    def _battery_tick(self) -> None:
        """The battery at :attr:`battery_period_us` (its time constants are minutes)."""
        dt_s = (self.t_us - self._last_battery_us) * 1e-6
        power = rotor_shaft_power_w(self.vehicle.rotor.torque_coeff_nm_per_radps2, self.state.rotor_radps)
        self.battery = battery_update(self.vehicle.battery, self.battery, power, dt_s, self.world.battery_scale)
        self._last_battery_us = self.t_us
        self._next_battery_us = self.t_us + self.battery_period_us

    def step(self, n: int = 1, until: Callable[[], bool] | None = None) -> bool:
        """Advance ``n`` physics steps; False (and no motion) once the run has diverged.

        ``until``, if given, is asked after every step or batch of steps: the call
        returns (True) as soon as it answers True.  A quiet batch in C (below) is one
        batch of up to 100 ms; it ends on the step where the launch monitor's vehicle part
        becomes final (``launch_monitor.vehicle_done``), so that predicate stops on its very step.

        Between the events that need a look after every step (a control tick, a
        recoil or push, a fault, a wind sample or a gust, the ground, the tube's exit,
        the rocket's and the monitor's periods), the plain steps of a vehicle in the air run in one
        kernel call (:func:`~sitl.physics.model.steps_in_flight`): the same floats as
        one call per step, without the interpreter between them.  A vehicle in quiet flight
        (GUIDED, holding or flying a line) has its ticks and steps run in C altogether
        (:mod:`sitl.runtime.quiet`, while :attr:`batch_ticks`): the same floats again.
        """
        has_ap = self.autopilot is not None
        done = 0
        while done < n:
            if self.status is not SimulationStatus.RUNNING:
                return False
            if until is not None and until():
                return True
            t_us = self.t_us
            if has_ap and t_us >= self._next_control_us:
                if self.batch_ticks:
                    progressed, ran = quiet.fly(self, n - done)
                    if progressed:
                        done += ran
                        continue
                self._control_tick()
                self._next_control_us += self.control_period_us
            elif not has_ap and t_us >= self._next_battery_us:
                self._battery_tick()  # with an autopilot, its tick does it
            world = self.world
            if not world.calm:
                held = world.wind_held_until_us()
                if held is not None and t_us >= held:
                    self._sample_wind()  # due now: sampled before the batch that flies through it
            k = self._plain_steps_due(n - done)
            if k >= 2:
                ran = self._plain_steps(k)
                if ran:
                    done += ran
                    continue
            if not self._one_step():
                return False
            done += 1
        return True

    def _plain_steps_due(self, limit: int) -> int:
        """How many of the next steps need nothing but the kernel (0: the next one needs a look)."""
        t_us, dt_us = self.t_us, self.dt_us
        world = self.world
        if (self.state.landed or world.faulty or world.pushing
                or (self._hold_throttle is not None and t_us < self._hold_end_us)
                or (self._recoil is not None and t_us < self._recoil_end_us)):
            return 0
        # Each event below is checked after a step: the batch ends on the step that reaches it.
        ends = [self._next_control_us if self.autopilot is not None else self._next_battery_us]
        if not world.calm:
            # The air is held between its samples (100 Hz): a batch may run up to the next one.
            held = world.wind_held_until_us()
            if held is None or t_us >= held:
                return 0
            ends.append(held)
        if self._tube_exit_us is not None:
            ends.append(self._tube_exit_us)
        if self._hang_fire is not None:
            ends.append(self._hang_fire[0])
        if self._stuck_release is not None:
            ends.append(self._stuck_release[0])
        rocket = self.rocket
        if rocket is not None and rocket.in_flight and self.fly_rocket_in_step:
            ends.append(self._rocket_t_us + ROCKET_PERIOD_US)
        monitor = self.launch_monitor
        if monitor is not None and not monitor.report.complete:
            ends.append(self._monitor_due_us)
        k = limit
        for end in ends:
            k = min(k, max(1, -(-(end - t_us) // dt_us)))
        return k

    def _plain_steps(self, k: int) -> int:
        """Run ``k`` plain steps (see :meth:`_plain_steps_due`) in one kernel call; returns how many ran
        (0: the state stopped being finite, so the caller redoes them one by one)."""
        self._push = None
        wind = None if self.world.calm else self.world.wind_ned_mps
        result, ran = steps_in_flight(self.state, self.throttle, self.dt_us * 1e-6, self.model, k, wind)
        if result.status is StepStatus.NONFINITE:
            return 0
        self.state = result.state
        self.t_us += ran * self.dt_us
        self._after_step(result)
        return ran

    def _one_step(self) -> bool:
        """One physics step with everything that can act on it; False if the run diverged."""
        dt_us = self.dt_us
        world = self.world
        t_us = self.t_us
        hold = self._hold_throttle
        throttle = hold if hold is not None and t_us < self._hold_end_us else self.throttle
        if world.faulty:
            throttle = world.throttles(throttle)
        external = None
        recoil = self._recoil
        if recoil is not None and t_us < self._recoil_end_us:
            # The last step of a pulse may be partial: scale the force to the overlap.
            frac = min(1.0, (self._recoil_end_us - t_us) / dt_us)
            external = recoil.wrench(self.state.q_wxyz, frac, t_us - self._recoil_start_us)
        push = self._push = world.push(t_us, self.model.mass.mass_kg, self.model.mass.inertia_kgm2) \
            if world.pushing else None
        if push is not None:
            if external is None:
                external = push
            else:
                f, t, pf, pt = external.force_frd_n, external.torque_frd_nm, push.force_frd_n, push.torque_frd_nm
                external = ExternalWrench((f[0] + pf[0], f[1] + pf[1], f[2] + pf[2]),
                                          (t[0] + pt[0], t[1] + pt[1], t[2] + pt[2]))
        st = self.state
        wind = None if world.calm else self._sample_wind()
        result = step(st, throttle, dt_us * 1e-6, self.model, external, wind)
        if result.status is StepStatus.NONFINITE:
            self._diverged()
            return False
        self.state = result.state
        self.t_us = t_us + dt_us
        self._after_step(result)
        return True

    def _sample_wind(self) -> Vec3:
        """The wind at this step (the world samples it at its own rate and holds it between), from
        the vehicle's height and its speed through the air (the turbulence's length scales)."""
        world, st = self.world, self.state
        w0 = world.wind_ned_mps
        vel = st.vel_ned_mps
        a, b, c = vel[0] - w0[0], vel[1] - w0[1], vel[2] - w0[2]
        return world.update(self.t_us, -st.pos_ned_m[2], math.sqrt(a * a + b * b + c * c))

    def _after_step(self, result: StepResult) -> None:
        """What follows a step: touchdowns, the tube's exit, the rocket's flight, the launch monitor."""
        t_us = self.t_us
        touchdown = None
        if result.touchdown_speed_mps is not None:
            touchdown = judge_touchdown(t_us, result.touchdown_speed_mps,
                                        result.touchdown_tilt_deg or 0.0, self.vehicle.crash_speed_mps)
            self.last_touchdown = touchdown
            if touchdown.crashed:
                self._crashed(touchdown)
        if self._tube_exit_us is not None and t_us >= self._tube_exit_us:
            self._rocket_exit(t_us)
        if self._hang_fire is not None and t_us >= self._hang_fire[0]:
            self._late_ignition()
        if self._stuck_release is not None and t_us >= self._stuck_release[0]:
            self._release()
        rocket = self.rocket
        if rocket is not None and rocket.in_flight and self.fly_rocket_in_step \
                and t_us - self._rocket_t_us >= ROCKET_PERIOD_US:
            rocket = self.fly_rocket_to(t_us)
        monitor = self.launch_monitor
        if monitor is not None and not monitor.report.complete and (
                touchdown is not None or t_us >= self._monitor_due_us
                or (rocket is not None and not rocket.in_flight)):
            self.look_at_launch(touchdown)

    def _stick(self, settings: LaunchSettings, fault: FaultDraw, vehicle: VehicleParams) -> LaunchOutcome:
        """The rocket sticks in its tube: its motor pushes the vehicle, whose mass stays what it was, for
        ``fault.stuck_s`` (0: the whole burn); then, if thrust is left, it is let go (:meth:`_release`)."""
        motor = vehicle.rocket.motor
        assert motor is not None   # only a motor-driven rocket sticks
        hold_s = fault.stuck_s if fault.stuck_s else motor.burn_time_s
        self._recoil = motor_faults.stuck_thrust(vehicle, min(hold_s, motor.burn_time_s), self.dt_us)
        self._recoil_start_us = self.t_us
        self._recoil_end_us = self.t_us + self._recoil.duration_us
        rest = motor.after(hold_s)
        if fault.stuck_s and rest.total_impulse_ns > 0.0:
            self._stuck_release = (self.t_us + int(round(hold_s * 1e6)), settings, replace(fault, stuck_s=None),
                                   motor_faults.with_motor(vehicle, rest))
        self.events.status("Launcher: the rocket is stuck in the tube (no break-wire), its motor burning",
                           Severity.CRITICAL)
        return LaunchOutcome(True, None, None, fault.describe())

    def _release(self) -> None:
        """The stuck rocket comes free and leaves the tube with what is left of its motor."""
        assert self._stuck_release is not None
        _, settings, fault, vehicle = self._stuck_release
        self._stuck_release = None
        self.events.status("Launcher: the rocket came free of the tube", Severity.CRITICAL)
        if self.autopilot is not None:
            self.autopilot.ignition(self.t_us)
        self._separate(None, settings, fault, None, vehicle)

    def _late_ignition(self) -> None:
        """A hang-fire's motor lights now, whatever the vehicle is doing by then."""
        assert self._hang_fire is not None
        _, speed, settings, fault = self._hang_fire
        self._hang_fire = None
        if not self.rocket_loaded:
            return  # another launch took the rocket meanwhile
        self.events.status(f"Launcher: late ignition, {fault.delay_s:.2f} s after the igniter (a hang-fire)",
                           Severity.CRITICAL)
        if self.autopilot is not None:
            self.autopilot.ignition(self.t_us)
        self._separate(speed, settings, fault, self._launch_prediction(speed, settings))

    # -- quiet flight (sitl.runtime.quiet): the state its C loop reads and hands back ------------
    def launch_forces_active(self) -> bool:
        """A launch acts on the vehicle now: the thesis model's held throttle, a recoil pulse, the
        rocket still in the tube, or a push (these need the step-by-step loop)."""
        t = self.t_us
        return ((self._hold_throttle is not None and t < self._hold_end_us)
                or (self._recoil is not None and t < self._recoil_end_us)
                or self._tube_exit_us is not None or self._push is not None or self._hang_fire is not None
                or self._stuck_release is not None)

    def quiet_times(self) -> tuple[int, int, int, int, int | None]:
        """(next control tick, next battery tick, next launch-monitor look, last battery tick, the
        rocket's next 100 Hz step or None when it is not flown here), all µs."""
        rocket = self.rocket
        flying = rocket is not None and rocket.in_flight and self.fly_rocket_in_step
        return (self._next_control_us, self._next_battery_us, self._monitor_due_us, self._last_battery_us,
                self._rocket_t_us + ROCKET_PERIOD_US if flying else None)

    def resume_after_quiet(self, t_us: int, next_control_us: int, monitor_due_us: int, state: VehicleState,
                           throttle: tuple[float, ...], battery: BatteryState, last_battery_us: int,
                           next_battery_us: int) -> None:
        """Take back the C loop's steps: the time, the next tick and look, the state, the
        throttles and the battery with its ticks."""
        self.t_us = t_us
        self._next_control_us = next_control_us
        self._monitor_due_us = monitor_due_us
        self.state = state
        self.throttle = throttle
        self.battery = battery
        self._last_battery_us, self._next_battery_us = last_battery_us, next_battery_us

    def fly_rocket_to(self, t_us: int) -> RocketState:
        """Fly the rocket from its last time to ``t_us`` (its impact, if it lands on the way, is an event)."""
        assert self.rocket is not None
        rocket = self.rocket = self._fly_rocket(self.rocket, t_us - self._rocket_t_us)
        self._rocket_t_us = t_us
        if not rocket.in_flight:
            self.events.append(RocketImpact(rocket.pos_ned_m))
        return rocket

    def look_at_launch(self, touchdown: Touchdown | None = None) -> None:
        """The launch monitor's look at the vehicle and the rocket now (and the report, once complete)."""
        monitor = self.launch_monitor
        assert monitor is not None
        self._monitor_due_us = self._next_monitor_us(self.t_us)
        monitor.update(self.t_us, self.state, self.rocket, touchdown)
        if monitor.report.complete:
            self.events.append(LaunchReportComplete(monitor.report))
            self.events.status("Launch report: " + monitor.report.summary())

    def _next_monitor_us(self, t_us: int) -> int:
        """When the launch monitor looks next: on the control ticks' grid (both 400 Hz), so that the
        steps between two ticks stay one kernel batch instead of being split where the monitor looks."""
        due = self._next_control_us if self.autopilot is not None else t_us + MONITOR_PERIOD_US
        while due <= t_us:
            due += MONITOR_PERIOD_US
        return due

    def _rocket_exit(self, t_us: int) -> None:
        """The rocket leaves the tube's muzzle: its state from the vehicle's now, plus its exit speed."""
        self._tube_exit_us = None
        s, la = self.state, self.vehicle.launcher
        u = la.direction_frd()
        muzzle = tuple(la.mount_frd_m[i] + u[i] * la.tube_length_m for i in range(3))
        com = self.model.mass.com_frd_m
        r = (muzzle[0] - com[0], muzzle[1] - com[1], muzzle[2] - com[2])
        p = body_to_ned(s.q_wxyz, r)
        w = body_to_ned(s.q_wxyz, cross(s.omega_frd_radps, r))
        un = body_to_ned(s.q_wxyz, u)
        ve = self._tube_exit_speed
        muzzle_vel: Vec3 = (s.vel_ned_mps[0] + w[0], s.vel_ned_mps[1] + w[1], s.vel_ned_mps[2] + w[2])
        self._muzzle_vel = muzzle_vel
        self.rocket = aim(RocketState((s.pos_ned_m[0] + p[0], s.pos_ned_m[1] + p[1], s.pos_ned_m[2] + p[2]),
                                      (muzzle_vel[0] + un[0] * ve, muzzle_vel[1] + un[1] * ve,
                                       muzzle_vel[2] + un[2] * ve)),
                          muzzle_vel, self._launch_error)   # a crooked or slow exit (SIM_LNCH_PNT, _VSD)
        self._rocket_t_us = t_us
        self.events.status(f"Rocket out of the tube at {ve:.1f} m/s")

    def _fly_rocket(self, rocket: RocketState, dt_us: int) -> RocketState:
        """Advance the rocket by ``dt_us``: ballistic, or under its motor's thrust (see rocket_flight)."""
        v = self.vehicle
        wind = self.world.steady_wind(-rocket.pos_ned_m[2])
        body = self._rocket_body
        if body is None:
            return rocket_step(rocket, dt_us * 1e-6, v.rocket.mass_kg, v.rocket.drag_area_m2, v.air_density_kgm3,
                               v.gravity_mps2, wind)
        t_s = (self._rocket_t_us - self._ignition_us) * 1e-6
        pos, vel = free_step(rocket.pos_ned_m, rocket.vel_ned_mps, t_s, dt_us * 1e-6, body, v.gravity_mps2, wind)
        self._rocket_stats(pos, vel)
        if pos[2] >= 0.0:
            p0 = rocket.pos_ned_m
            frac = p0[2] / (p0[2] - pos[2]) if pos[2] != p0[2] else 1.0
            return RocketState((p0[0] + frac * (pos[0] - p0[0]), p0[1] + frac * (pos[1] - p0[1]), 0.0), vel, False)
        return RocketState(pos, vel)

    def _rocket_stats(self, pos: Vec3, vel: Vec3) -> None:
        """Apogee, largest speed and Mach of a powered rocket, into the launch report."""
        monitor = self.launch_monitor
        if monitor is None:
            return
        r = monitor.report
        speed = math.sqrt(vel[0] ** 2 + vel[1] ** 2 + vel[2] ** 2)
        r.rocket_apogee_m = max(r.rocket_apogee_m or 0.0, -pos[2])
        r.rocket_max_speed_mps = max(r.rocket_max_speed_mps or 0.0, speed)
        r.rocket_max_mach = max(r.rocket_max_mach or 0.0, speed / atmosphere.speed_of_sound_mps(-pos[2]))

    def finish_rocket(self, dt_s: float = 0.005, max_s: float = 600.0) -> RocketState | None:
        """Fly the rocket alone to its impact (the vehicle no longer matters to it): for studies."""
        if self._tube_exit_us is not None:
            self._rocket_exit(self.t_us)
        rocket = self.rocket
        dt_us = int(dt_s * 1e6)
        if rocket is not None and self._rocket_body is None:
            # Ballistic: one call (the compiled coast when it is built; the same floats as the loop below).
            v = self.vehicle
            rocket, n = coast(rocket, dt_us * 1e-6, -(-int(max_s * 1e6) // dt_us), v.rocket.mass_kg,
                              v.rocket.drag_area_m2, v.air_density_kgm3, v.gravity_mps2, self.world.wind_profile())
            self._rocket_t_us += n * dt_us
            self.rocket = rocket
            return rocket
        t = 0
        while rocket is not None and rocket.in_flight and t < max_s * 1e6:
            rocket = self._fly_rocket(rocket, dt_us)
            self._rocket_t_us += dt_us
            t += dt_us
        self.rocket = rocket
        return rocket

    def _crashed(self, touchdown: Touchdown) -> None:
        """Record a crash; the autopilot disarms, as ArduCopter's crash check does.

        The simulation carries on (the vehicle lies where it fell and can be reset
        or re-armed), and so does the link.
        """
        self.crash = touchdown
        self.events.status(f"Crash: {touchdown.reason}", Severity.CRITICAL)
        if self.autopilot is not None:
            self.autopilot.crash_disarm()

    @property
    def crashed(self) -> bool:
        """True once the vehicle has crashed since the last reset."""
        return self.crash is not None

    def _diverged(self) -> None:
        self.status = SimulationStatus.DIVERGED
        self.status_reason = (f"physics diverged at t = {self.t_s:.3f} s (non-finite state); "
                              "the last finite state is kept")
        self.events.status("Simulation stopped: " + self.status_reason, Severity.EMERGENCY)

    def run_for(self, seconds: float) -> bool:
        """Advance by ``seconds`` of simulated time (rounded to whole steps)."""
        return self.step(max(0, int(round(seconds * 1e6 / self.dt_us))))

    def run_until(self, done: Callable[["Simulation"], bool], timeout_s: float,
                  check_every: int = 10) -> bool:
        """Step until ``done(self)`` or ``timeout_s`` simulated seconds; True if done."""
        end = self.t_us + int(timeout_s * 1e6)
        while self.t_us < end:
            if done(self):
                return True
            if not self.step(check_every):
                return False
        return done(self)
