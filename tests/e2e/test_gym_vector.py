"""The environments under Gymnasium's vector envs, in this process and in worker processes:
the same seeds give the same episodes bit for bit, and a crash terminates (and autoresets)."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import sitl.gym  # noqa: E402,F401  (registers the environments)

pytestmark = pytest.mark.e2e

N_ENVS = 3
STEPS = 400  # 4 s at 100 Hz: every launch (at 1-3 s) and the first of its recovery


def _make(**kwargs):
    return lambda: gym.make(sitl.gym.LAUNCH_RECOVERY_ID, **kwargs)


def _run(vec, actions):
    obs, _ = vec.reset(seed=11)
    trace = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, info = vec.step(a)
        trace.append(obs)
        rewards.append(r)
    return np.array(trace), np.array(rewards)


def test_sync_and_async_vector_envs_fly_the_same_episodes_bit_for_bit():
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.2, 0.2, size=(STEPS, N_ENVS, 4)).astype(np.float32)
    actions[:, 0, :] = 0.0  # the first environment: the built-in autopilot alone
    sync = gym.vector.SyncVectorEnv([_make() for _ in range(N_ENVS)])
    obs_s, rew_s = _run(sync, actions)
    sync.close()
    vec = gym.vector.AsyncVectorEnv([_make() for _ in range(N_ENVS)])
    try:
        obs_a, rew_a = _run(vec, actions)
    finally:
        vec.close()
    assert obs_s.shape == (STEPS + 1, N_ENVS, 20)
    assert np.array_equal(obs_s, obs_a) and np.array_equal(rew_s, rew_a)
    # The three seeds (11, 12, 13) are three different episodes, and each launched.
    assert not np.array_equal(obs_s[-1, 0], obs_s[-1, 1])
    phase = sitl.gym.observation.INDEX["phase"]
    assert (obs_s[-1, :, phase] >= 2.0).all()


def test_a_crash_terminates_and_the_vector_env_starts_a_new_episode():
    # Environment 0 cuts its thrust and falls from 50 m; environment 1 hovers.
    probe = sitl.gym.HoverEnv()
    model = probe.sim.model
    hover = 2.0 * model.mass.mass_kg * probe.sim.vehicle.gravity_mps2 / (4 * probe.sim.vehicle.rotor.max_thrust_n) - 1.0
    vec = gym.vector.AsyncVectorEnv([_make(action_mode="rate_thrust", episode_s=30.0) for _ in range(2)])
    try:
        vec.reset(seed=5)
        fell_at = None
        for step in range(600):
            a = np.array([[0.0, 0.0, 0.0, -1.0], [0.0, 0.0, 0.0, hover]], np.float32)
            obs, r, term, trunc, info = vec.step(a)
            if term[0]:
                fell_at = step
                assert info["crashed"][0] and r[0] < -99.0 and not term[1]
                break
        assert fell_at is not None and 300 <= fell_at <= 450  # about 3.2 s of free fall
        # The next step is the autoreset: a new episode in the hover, at 50 m.
        obs, r, term, trunc, info = vec.step(np.zeros((2, 4), np.float32))
        z = sitl.gym.observation.INDEX["setpoint"]
        assert obs[0, z][2] == pytest.approx(-50.0) and not term.any()
    finally:
        vec.close()
