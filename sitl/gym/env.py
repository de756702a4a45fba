"""Gymnasium environments: the rocket-carrying vehicle in its 50 m hover, a launch, its recovery.

``LaunchRecoveryEnv`` (registered as ``rocket_quad_sitl/LaunchRecovery-v0``): the episode starts
in the study's hover (armed, GUIDED, holding 50 m with the rocket loaded), the launch comes at a
drawn time with drawn conditions (:mod:`.episode`), and the agent helps the vehicle recover.
``HoverEnv`` (``rocket_quad_sitl/Hover-v0``) is the warm-up: the same hover, world and noise, no
launch.  The manual is ``docs/gym.md``; the observation is :mod:`.observation`, the reward
:mod:`.reward`.

The agent acts every ``1/agent_rate_hz`` s (100 Hz by default; the autopilot ticks at 400 Hz and
the physics at 1 kHz underneath), its action held in between, in one of two modes, each a MAVLink
interface a real vehicle takes from a companion computer (:mod:`sitl.autopilot.control.offboard`):

* ``"residual"`` (default): added to the built-in cascade's output, as ``SET_ACTUATOR_CONTROL_TARGET``'s
  controls are: ``a[0:3]`` × ``residual_limits[0:3]`` in the rate loops' normalised roll, pitch and
  yaw output (ArduCopter's units: 1 is an axis's whole authority), ``a[3]`` × ``residual_limits[3]``
  as a fraction of the vehicle's weight added to the collective.  A zero action is the built-in
  autopilot exactly (and flies its compiled fast path).
* ``"rate_thrust"``: body rates and collective thrust, as ``SET_ATTITUDE_TARGET`` with the attitude
  ignored: ``a[0:3]`` × ``max_rates_dps`` the roll, pitch and yaw rate targets (FRD), ``(a[3] + 1) / 2``
  the collective as a fraction of the rotors' full thrust (the loaded hover is about 0.55 on the
  default vehicle); the autopilot's rate loops and mixer do the rest.

Each action component is -1..1 (values outside are clipped; a non-finite one is an error).  The
episode terminates on a crash (a touchdown ArduCopter's crash check calls one), a tilt past
``tilt_limit_deg`` or a diverged simulation, and is truncated after ``episode_s`` seconds.

A reset re-seeds and restarts the one simulation built at construction
(:meth:`~sitl.runtime.simulation.Simulation.restart`): no file is read and the vehicle is not
parsed again, and an episode is the same, float for float, whichever environment or process runs it.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sitl.autopilot.control.offboard import OffboardCommand, OutputResidual, RateThrust
from sitl.autopilot.launch_sequence import tilt_deg
from sitl.config import load_vehicle
from sitl.gym import observation
from sitl.gym.episode import Episode, EpisodeSource
from sitl.gym.reward import RewardWeights, step_reward
from sitl.runtime.simulation import Simulation, SimulationStatus
from sitl.study.runs import apply_inputs, vehicle_outcome
from sitl.study.spec import Study

ACTION_MODES = ("residual", "rate_thrust")
#: ``reset(options=...)`` keys
OPTIONS = ("inputs", "launch_time_s")


def _positive(name: str, value: Any, lo: float, hi: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not lo <= value <= hi:
        raise ValueError(f"{name}: expected a number {lo:g}..{hi:g}, got {value!r}")
    return float(value)


def _limits(name: str, value: Sequence[float], n: int, lo: float, hi: float) -> tuple[float, ...]:
    try:
        items = tuple(value)
    except TypeError:
        raise ValueError(f"{name}: expected {n} numbers, got {value!r}") from None
    if len(items) != n:
        raise ValueError(f"{name}: expected {n} numbers, got {len(items)}")
    return tuple(_positive(f"{name}[{i}]", v, lo, hi) for i, v in enumerate(items))


class LaunchRecoveryEnv(gym.Env):
    """Recover the vehicle from its rocket's launch (see the module docstring and ``docs/gym.md``)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, study: str | Mapping[str, Any] | Study | None = None, *, point: int = 0,
                 launch_time_s: Any = None, episode_s: float = 10.0, agent_rate_hz: float = 100.0,
                 action_mode: str = "residual", observe_truth: bool = False,
                 reward: Mapping[str, float] | RewardWeights | None = None, tilt_limit_deg: float = 60.0,
                 residual_limits: Sequence[float] = (0.2, 0.2, 0.2, 0.2),
                 max_rates_dps: Sequence[float] = (200.0, 200.0, 90.0),
                 render_mode: str | None = None, launch: bool = True) -> None:
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode: expected one of {ACTION_MODES}, got {action_mode!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.source = EpisodeSource(study, point, launch_time_s, launch)
        self.episode_s = _positive("episode_s", episode_s, 0.01, 3600.0)
        rate = _positive("agent_rate_hz", agent_rate_hz, 1.0, 1000.0)
        self.action_mode = action_mode
        self.observe_truth = bool(observe_truth)
        self.weights = RewardWeights.from_mapping(reward)
        self.tilt_limit_rad = math.radians(_positive("tilt_limit_deg", tilt_limit_deg, 1.0, 180.0))
        self.residual_limits = _limits("residual_limits", residual_limits, 4, 0.0, 1.0)
        self.max_rates_radps = tuple(math.radians(v) for v in _limits("max_rates_dps", max_rates_dps, 3, 0.0, 2000.0))
        self.render_mode = render_mode

        cfg = load_vehicle(self.source.vehicle_path())  # the one file read: at construction, never at a reset
        self.sim = Simulation(cfg.vehicle, scenario=self.source.study.scenario,
                              param_overrides=cfg.param_overrides, seed=0)
        # Nothing needs the rocket's flight but a picture of it: studies fly it to its impact at the end.
        self.sim.fly_rocket_in_step = render_mode is not None
        dt_us = self.sim.dt_us
        period_us = round(1e6 / rate)
        if period_us % dt_us:
            raise ValueError(f"agent_rate_hz: {rate:g} Hz is not a whole number of {dt_us} µs physics steps "
                             f"(e.g. 100, 200, 250, 500 Hz)")
        self.agent_rate_hz = rate
        self._period_us = period_us
        self._dt_s = period_us * 1e-6
        self._end_us = round(self.episode_s * 1e6)

        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        low, high = observation.bounds()
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.episode: Episode | None = None
        self._launch_us: int | None = None
        self._launched_us: int | None = None
        self._setpoint = (0.0, 0.0, 0.0)
        self._yaw_sp = 0.0
        self._renderer: Any = None
        self.launch_refusal: str | None = None

    # -- the episode -------------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode: drawn from the environment's generator (``seed`` re-seeds it, as Gymnasium says).

        ``options``: ``inputs`` (dotted study keys, e.g. ``{"launch.velocity_mps": 80}``) replace
        drawn values; ``launch_time_s`` replaces the drawn launch time.
        """
        super().reset(seed=seed)
        options = dict(options or {})
        for key in options:
            if key not in OPTIONS:
                raise ValueError(f"options.{key}: unknown (known: {', '.join(OPTIONS)})")
        ep = self.source.draw(int(self.np_random.integers(0, 2**63 - 1)))
        inputs = dict(ep.inputs)
        for key, value in dict(options.get("inputs") or {}).items():
            if key not in inputs:
                raise ValueError(f"options.inputs.{key}: not an input of this environment's study "
                                 f"(its inputs: {', '.join(sorted(inputs))})")
            inputs[key] = value
        t_launch = ep.launch_time_s
        if "launch_time_s" in options and self.source.launch:
            t_launch = _positive("options.launch_time_s", options["launch_time_s"], 0.0, 600.0)
        self.episode = Episode(ep.seed, inputs, t_launch)

        sim = self.sim
        sim.restart(ep.seed)
        velocity, self._launch_args = apply_inputs(sim, inputs)
        self._velocity = 0.0 if velocity is None else velocity
        dt = sim.dt_us
        self._launch_us = None if t_launch is None else int(round(t_launch * 1e6 / dt)) * dt
        self._launched_us = None
        self.launch_refusal = None
        self._setpoint = sim.state.pos_ned_m
        assert sim.autopilot is not None  # made with one
        self._yaw_sp = sim.autopilot.yaw_target
        if self._launch_us == 0:
            self._fire()
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Hold ``action`` for one agent period; (observation, reward, terminated, truncated, info)."""
        a = self._action(action)
        sim = self.sim
        ap = sim.autopilot
        assert ap is not None, "reset() first"
        ap.offboard = self._command(a)
        end_us = sim.t_us + self._period_us
        alive = True
        if self._launch_us is not None and self._launched_us is None and self._launch_us < end_us:
            alive = self._advance_to(self._launch_us)
            if alive:
                self._fire()
        if alive:
            alive = self._advance_to(end_us)
        if sim.events:
            sim.events.clear()  # the link's texts: nobody reads them here

        s = sim.state
        tilt_d = tilt_deg(s.q_wxyz)
        tilt = math.radians(tilt_d)
        sp = self._current_setpoint()
        dx, dy, dz = s.pos_ned_m[0] - sp[0], s.pos_ned_m[1] - sp[1], s.pos_ned_m[2] - sp[2]
        distance = math.sqrt(dx * dx + dy * dy + dz * dz)
        height_loss = max(0.0, dz)  # z is down: below the setpoint
        crashed = sim.crashed or not alive or sim.status is not SimulationStatus.RUNNING
        over_tilt = tilt > self.tilt_limit_rad
        terminated = crashed or over_tilt
        truncated = not terminated and sim.t_us >= self._end_us
        effort = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3]) * 0.25
        reward = step_reward(self.weights, self._dt_s, height_loss, distance, tilt, effort, terminated)
        info = self._info()
        info.update(tilt_deg=tilt_d, distance_m=distance, height_loss_m=height_loss,
                    crashed=crashed, over_tilt=over_tilt)
        if terminated or truncated:
            info["episode_report"] = vehicle_outcome(sim)
        return self._observe(sp), reward, terminated, truncated, info

    # -- what happens inside a step ----------------------------------------------------------------

    @staticmethod
    def _action(action: Any) -> list[float]:
        """The action as 4 floats clipped to -1..1 (ValueError for another shape or a non-finite value)."""
        if type(action) is np.ndarray and action.shape == (4,):
            values = action.tolist()  # the usual case: floats, without a conversion
        else:
            values = np.asarray(action, dtype=np.float64).reshape(-1).tolist()
        if len(values) != 4:
            raise ValueError(f"action: expected 4 values, got shape {np.shape(action)}")
        for v in values:
            if not math.isfinite(v):
                raise ValueError(f"action: must be finite, got {values}")
        return [-1.0 if v < -1.0 else 1.0 if v > 1.0 else v for v in values]

    def _command(self, a: list[float]) -> OffboardCommand | None:
        if self.action_mode == "residual":
            if not any(a):
                return None  # the cascade exactly (and its compiled quiet flight)
            lim = self.residual_limits
            return OutputResidual((a[0] * lim[0], a[1] * lim[1], a[2] * lim[2]), a[3] * lim[3])
        r = self.max_rates_radps
        return RateThrust((a[0] * r[0], a[1] * r[1], a[2] * r[2]), (a[3] + 1.0) * 0.5)

    def _advance_to(self, t_us: int) -> bool:
        sim = self.sim
        n = (t_us - sim.t_us) // sim.dt_us
        return sim.step(n) if n > 0 else sim.status is SimulationStatus.RUNNING

    def _fire(self) -> None:
        sim = self.sim
        self._launched_us = sim.t_us
        out = sim.launch(self._velocity, **self._launch_args)
        if not out.accepted:
            self.launch_refusal = out.reason or "refused"

    def _current_setpoint(self) -> tuple[float, float, float]:
        """What the autopilot holds (kept through an open-loop window, when it asks for nothing)."""
        ap = self.sim.autopilot
        target = ap.last_target if ap is not None else None
        if target is not None:
            self._setpoint = target.pos_ned_m
            self._yaw_sp = target.yaw_rad
        return self._setpoint

    def _observe(self, sp: tuple[float, float, float] | None = None) -> np.ndarray:
        sim = self.sim
        ap = sim.autopilot
        assert ap is not None
        state = sim.state if self.observe_truth else ap.state
        if sp is None:
            sp = self._current_setpoint()
        launched_us = self._launched_at_us()
        t_launch = 0.0 if launched_us is None else (sim.t_us - launched_us) * 1e-6
        phase = 0.0 if launched_us is None else observation.PHASE[ap.launch.phase]
        return observation.observe(state, sp, self._yaw_sp, t_launch, phase, sim.throttle)

    def _launched_at_us(self) -> int | None:
        """When the rocket left (µs), None before the launch or when it was refused."""
        return self._launched_us if self.launch_refusal is None else None

    def _info(self) -> dict[str, Any]:
        return {"t_s": self.sim.t_us * 1e-6, "launched": self._launched_at_us() is not None,
                "launch_refusal": self.launch_refusal}

    # -- pictures ----------------------------------------------------------------------------------

    def render(self) -> np.ndarray | None:
        """An RGB picture (H, W, 3 uint8) of the vehicle and the rocket, side and top views."""
        if self.render_mode is None:
            gym.logger.warn("render() without render_mode: make the environment with render_mode='rgb_array'")
            return None
        if self._renderer is None:
            from sitl.gym.render import Renderer
            self._renderer = Renderer()
        return self._renderer.draw(self.sim, self._current_setpoint())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class HoverEnv(LaunchRecoveryEnv):
    """The warm-up task: the same hover, world and sensor noise, and no launch (``Hover-v0``)."""

    def __init__(self, study: str | Mapping[str, Any] | Study | None = None, **kwargs: Any) -> None:
        if "launch" in kwargs:
            raise TypeError("HoverEnv has no launch: use LaunchRecoveryEnv")
        super().__init__(study, launch=False, **kwargs)
