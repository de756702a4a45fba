"""The Gymnasium environments: Gymnasium's own checker, the episode's determinism, the built-in
autopilot under a zero residual, the physics of an action, termination, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import sitl.gym  # noqa: E402  (registers the environments)
from sitl.config import load_vehicle  # noqa: E402
from sitl.gym import HoverEnv, LaunchRecoveryEnv, observation  # noqa: E402
from sitl.gym.baseline import BuiltinPolicy, evaluate  # noqa: E402
from sitl.runtime.simulation import Simulation  # noqa: E402
from sitl.study.runs import apply_inputs  # noqa: E402
from sitl.study.spec import StudyError  # noqa: E402

CALM = {"launch": {"velocity_mps": 60.0}}


def episode(env, seed, actions):
    """Observations, rewards and flags of one episode under a fixed action sequence."""
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            break
    return out


def same(a, b) -> bool:
    for x, y in zip(a, b, strict=True):
        if isinstance(x, tuple):
            if not (np.array_equal(x[0], y[0]) and x[1:] == y[1:]):
                return False
        elif not np.array_equal(x, y):
            return False
    return True


@pytest.mark.parametrize("env_id", [sitl.gym.LAUNCH_RECOVERY_ID, sitl.gym.HOVER_ID])
def test_gymnasium_check_env_passes(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    check_env(env.unwrapped)
    frame = env.unwrapped.render()
    assert frame.dtype == np.uint8 and frame.shape == (360, 640, 3) and frame.std() > 0  # a picture
    env.close()


@pytest.mark.parametrize("mode", ["residual", "rate_thrust"])
def test_an_episode_is_a_function_of_its_seed_in_a_used_or_a_new_environment(mode):
    rng = np.random.default_rng(5)
    scale = 0.3 if mode == "residual" else 0.05
    actions = [np.concatenate([rng.uniform(-scale, scale, 3), [rng.uniform(-0.05, 0.05) + (0.1 if mode != "residual" else 0)]])
               .astype(np.float32) for _ in range(250)]
    used = LaunchRecoveryEnv(action_mode=mode, launch_time_s=0.5, episode_s=2.5)
    episode(used, 99, actions)  # another episode first: its wind, noise and launch must leave nothing behind
    a = episode(used, 7, actions)
    b = episode(LaunchRecoveryEnv(action_mode=mode, launch_time_s=0.5, episode_s=2.5), 7, actions)
    assert len(a) == 251 and same(a, b)
    c = episode(used, 8, actions)
    assert not np.array_equal(a[-1][0], c[-1][0])  # another seed, another episode


def test_a_zero_residual_is_the_built_in_autopilot_float_for_float():
    env = LaunchRecoveryEnv(launch_time_s=1.0, episode_s=3.0)
    env.reset(seed=3)
    ep = env.episode
    while True:
        *_, term, trunc, _ = env.step(np.zeros(4, np.float32))
        if term or trunc:
            break
    cfg = load_vehicle("default")
    sim = Simulation(cfg.vehicle, scenario="hover50", param_overrides=cfg.param_overrides, seed=ep.seed)
    velocity, launch = apply_inputs(sim, ep.inputs)
    sim.run_for(1.0)
    assert sim.launch(velocity, **launch).accepted
    sim.run_for(2.0)
    assert sim.t_us == env.sim.t_us and sim.state == env.sim.state and sim.throttle == env.sim.throttle


def test_the_observation_is_the_estimate_and_follows_the_launch():
    env = LaunchRecoveryEnv(CALM, launch_time_s=0.2, episode_s=3.0)
    obs, _ = env.reset(seed=1)
    i = observation.INDEX
    assert obs[i["phase"]][0] == 0.0 and obs[i["setpoint"]][2] == pytest.approx(-50.0)
    assert obs[i["throttle"]][0] == pytest.approx(env.sim.model.hover_throttles()[0], rel=1e-6)
    phases, t_launch = [], []
    for _ in range(250):  # recovered: back within its bounds for 1 s (about 0.4 s after the launch)
        obs, *_ = env.step(np.zeros(4))
        phases.append(obs[i["phase"]][0])
        t_launch.append(obs[i["t_launch"]][0])
    assert phases[0] == 0.0 and 2.0 in phases and phases[-1] == 3.0  # carrying, recovering, recovered
    assert t_launch[-1] == pytest.approx(2.3, abs=1e-4) and t_launch[0] == 0.0
    est, truth = env.sim.autopilot.state, env.sim.state
    assert obs[i["vel"]] == pytest.approx(np.array(est.vel_ned_mps, np.float32))
    assert est.vel_ned_mps != truth.vel_ned_mps  # it is the estimate, not the truth
    env_t = LaunchRecoveryEnv(CALM, launch_time_s=0.2, observe_truth=True)
    obs, _ = env_t.reset(seed=1)
    obs, *_ = env_t.step(np.zeros(4))
    assert obs[i["vel"]] == pytest.approx(np.array(env_t.sim.state.vel_ned_mps, np.float32))


def test_a_collective_residual_lifts_the_vehicle_and_costs_effort():
    def climb(a3):
        env = HoverEnv(CALM)
        env.reset(seed=2)
        total = 0.0
        for _ in range(20):  # 0.2 s
            obs, r, *_ = env.step(np.array([0.0, 0.0, 0.0, a3], np.float32))
            total += r
        return -env.sim.state.vel_ned_mps[2], total
    up0, r0 = climb(0.0)
    up1, r1 = climb(1.0)  # +20 % of the weight: about 2 m/s² up before the altitude loop answers
    assert abs(up0) < 0.01 and 0.15 < up1 < 0.45
    assert r1 < r0 < 0.0


def test_no_thrust_falls_and_the_crash_terminates_with_its_penalty():
    env = HoverEnv(CALM, action_mode="rate_thrust", episode_s=20.0)
    env.reset(seed=4)
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(np.array([0.0, 0.0, 0.0, -1.0], np.float32))
        steps += 1
        if term or trunc:
            break
    # 50 m in free fall (with the rotors' drag) takes a little over sqrt(2·50/g) = 3.19 s
    assert term and not trunc and info["crashed"] and 3.1 < steps / 100 < 4.5
    assert r < -env.weights.crash + 1.0 and info["episode_report"]["crashed"]


def test_a_roll_past_the_tilt_limit_terminates():
    env = HoverEnv(CALM, action_mode="rate_thrust", tilt_limit_deg=45.0)
    env.reset(seed=4)
    for _ in range(100):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0, 0.0, 0.1], np.float32))
        if term:
            break
    assert term and info["over_tilt"] and 45.0 < info["tilt_deg"] < 60.0 and not info["crashed"]


def test_the_built_in_policy_recovers_and_its_statistics_are_the_studys():
    env = LaunchRecoveryEnv()  # 10 s: the launch at 1-3 s, its recovery and the 1 s that confirms it
    rows, summary = evaluate(env, BuiltinPolicy(env), 4, seed=10)
    assert [r["seed"] for r in rows] == [10, 11, 12, 13] and summary["launched"] == 4
    assert summary["recovered_fraction"] == 1.0 and summary["recovered_ci95"][1] == 1.0
    assert 0.0 < summary["max_tilt_deg"]["p95"] < 30.0
    with pytest.raises(ValueError, match="residual"):
        BuiltinPolicy(LaunchRecoveryEnv(action_mode="rate_thrust"))


def test_reset_options_replace_the_draws():
    env = LaunchRecoveryEnv()
    env.reset(seed=1, options={"inputs": {"launch.velocity_mps": 80.0}, "launch_time_s": 0.0})
    assert env.sim.launch_monitor is not None and env.sim.launch_monitor.report.rocket_speed_mps == 80.0
    with pytest.raises(ValueError, match="options.inputs.launch.speed"):
        env.reset(options={"inputs": {"launch.speed": 1}})
    with pytest.raises(ValueError, match="options.when"):
        env.reset(options={"when": 1})


@pytest.mark.parametrize("kwargs,match", [
    ({"agent_rate_hz": 300.0}, "agent_rate_hz"),
    ({"agent_rate_hz": float("nan")}, "agent_rate_hz"),
    ({"action_mode": "torque"}, "action_mode"),
    ({"reward": {"hieght": 1.0}}, "reward.hieght"),
    ({"reward": {"crash": -1.0}}, "reward.crash"),
    ({"residual_limits": (0.2, 0.2)}, "residual_limits"),
    ({"episode_s": 0.0}, "episode_s"),
    ({"render_mode": "human"}, "render_mode"),
])
def test_bad_settings_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        LaunchRecoveryEnv(**kwargs)


def test_bad_study_and_bad_actions_are_named():
    with pytest.raises(StudyError, match="launch.velocty_mps"):
        LaunchRecoveryEnv({"launch": {"velocty_mps": 60}})
    with pytest.raises(StudyError, match="launch_time_s"):
        LaunchRecoveryEnv(launch_time_s={"uniform": [-5, 1]})
    env = LaunchRecoveryEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.0, math.nan, 0.0, 0.0]))
    with pytest.raises(ValueError, match="4 values"):
        env.step(np.zeros(3))
