"""Scoring a policy on seeded episodes, and the built-in autopilot as the policy to beat.

A *policy* is a callable from an observation (float32 vector, :mod:`.observation`) to an action
(4 values, -1..1).  :func:`evaluate` runs one episode per seed, ``seed``, ``seed + 1``, ...
(episode ``i`` is ``env.reset(seed=seed + i)``: the same episodes for every policy scored with the
same seed), and returns a row per episode (the launch report's figures, as a dispersion study's
run has them, plus the return) and the study's statistics over them
(:func:`sitl.study.summary.point_summary`: the recovered fraction with its Wilson 95 % interval,
height loss, tilt and recovery time percentiles).
"""

from __future__ import annotations

import importlib
from typing import Any, Callable

import numpy as np

from sitl.study.summary import point_summary, spread

Policy = Callable[[np.ndarray], Any]


class BuiltinPolicy:
    """The built-in ArduCopter-style autopilot alone: a zero residual, i.e. the cascade exactly."""

    def __init__(self, env: Any) -> None:
        mode = getattr(env.unwrapped, "action_mode", None)
        if mode != "residual":
            raise ValueError(f"the built-in policy acts in the residual mode (a zero residual), not in {mode!r}")
        self._zero = np.zeros(4, dtype=np.float32)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._zero


def load_policy(spec: str, env: Any) -> Policy:
    """``builtin``, or ``package.module:NAME`` where NAME is a policy factory called with the environment."""
    if spec == "builtin":
        return BuiltinPolicy(env)
    module, _, name = spec.partition(":")
    if not module or not name:
        raise ValueError(f"policy: expected 'builtin' or 'package.module:factory', got {spec!r}")
    try:
        factory = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"policy: cannot load {spec!r}: {exc}") from None
    return factory(env)


def run_episode(env: Any, policy: Policy, seed: int) -> dict[str, Any]:
    """One seeded episode: its launch report's figures, return, steps and how it ended."""
    obs, _ = env.reset(seed=seed)
    total = 0.0
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += float(reward)
        steps += 1
        if terminated or truncated:
            break
    row = {"seed": seed, "return": total, "steps": steps, "terminated": bool(terminated)}
    row.update(info["episode_report"])
    return row


def evaluate(env: Any, policy: Policy, episodes: int, seed: int) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Rows and statistics of ``episodes`` seeded episodes (see the module docstring)."""
    rows = [run_episode(env, policy, seed + i) for i in range(episodes)]
    summary = point_summary(0, {}, episodes, rows)
    del summary["rocket_impact"]  # the environment does not fly the rocket to its impact
    summary["return"] = spread([r["return"] for r in rows])
    summary["return"]["mean"] = float(np.mean([r["return"] for r in rows])) if rows else None
    summary["terminated"] = sum(1 for r in rows if r["terminated"])
    return rows, summary
