#!/usr/bin/env python3
"""Learn a residual on the built-in autopilot for launch recovery, and compare it with the autopilot alone.

  pip install -e '.[rl]'
  python examples/learn_residual.py                       # about 5 minutes on one core
  python examples/learn_residual.py --generations 40 --out runs/residual.json

The policy is linear in a dozen features of the observation (the position and velocity errors,
the roll and pitch, the body rates, whether a recovery is under way), its four outputs the
residual on the cascade's roll, pitch, yaw and collective (``LaunchRecovery-v0``'s ``residual``
mode), clipped to -1..1.  All its weights start at zero, i.e. at the built-in autopilot, and CMA-ES
(the ``cma`` package) searches them on the mean return of a few training episodes a generation
(the same episodes for every candidate of a generation, new ones each generation).  The result is
then scored, with the built-in autopilot beside it, on 100 held-out seeds that training never saw
(``tools/gym_baseline.py``'s statistics: recovered fraction with its interval, height loss and tilt
percentiles, and the return).  It prints both and, with ``--out``, writes them and the weights as JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

#: held-out evaluation seeds start here; training seeds are drawn below it
HELD_OUT_SEED = 10_000_000
ENV_KWARGS: dict[str, Any] = {"episode_s": 6.0, "launch_time_s": {"uniform": [0.5, 1.5]}}
N_FEATURES = 13  # 12 features and a bias


def features(obs: np.ndarray) -> np.ndarray:
    """The policy's inputs: position error (1 m), velocity (1 m/s), roll and pitch (≈ 2 q_x, 2 q_y; 0.2
    rad), body rates (1 rad/s), recovering (0/1), and 1 for the bias."""
    from sitl.gym.observation import INDEX
    q = obs[INDEX["q"]]
    return np.concatenate((obs[INDEX["pos_err"]], obs[INDEX["vel"]], (2.0 * q[1] / 0.2, 2.0 * q[2] / 0.2),
                           obs[INDEX["omega"]], (1.0 if obs[INDEX["phase"]][0] == 2.0 else 0.0, 1.0)))


class LinearPolicy:
    """action = clip(W · features(obs), -1, 1), W of shape (4, 13)."""

    def __init__(self, weights: np.ndarray) -> None:
        self.w = np.asarray(weights, dtype=np.float64).reshape(4, N_FEATURES)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return np.clip(self.w @ features(obs), -1.0, 1.0).astype(np.float32)


def mean_return(env, policy, seeds) -> float:
    from sitl.gym.baseline import run_episode
    return float(np.mean([run_episode(env, policy, int(s))["return"] for s in seeds]))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--generations", type=int, default=25, help="CMA-ES generations (default %(default)s)")
    ap.add_argument("--train-episodes", type=int, default=3, help="episodes per candidate (default %(default)s)")
    ap.add_argument("--popsize", type=int, default=12, help="candidates per generation (default %(default)s)")
    ap.add_argument("--sigma", type=float, default=0.1, help="CMA-ES's initial step (default %(default)s)")
    ap.add_argument("--test-episodes", type=int, default=100, help="held-out episodes (default %(default)s)")
    ap.add_argument("--seed", type=int, default=1, help="the search's seed (default %(default)s)")
    ap.add_argument("--out", type=Path, default=None, help="write the results and the weights here (JSON)")
    args = ap.parse_args(argv)
    if args.generations < 1 or args.train_episodes < 1 or args.popsize < 2 or args.test_episodes < 1 \
            or not args.sigma > 0:
        ap.error("generations, episodes and sigma must be positive, popsize at least 2")
    try:
        import cma
    except ImportError:
        print("learn_residual: cma is missing: pip install -e '.[rl]'", file=sys.stderr)
        return 2
    from sitl.gym import LaunchRecoveryEnv
    from sitl.gym.baseline import BuiltinPolicy, evaluate

    env = LaunchRecoveryEnv(**ENV_KWARGS)
    rng = np.random.default_rng(args.seed)
    es = cma.CMAEvolutionStrategy(np.zeros(4 * N_FEATURES), args.sigma,
                                  {"popsize": args.popsize, "seed": args.seed, "verbose": -9})
    t0 = time.perf_counter()
    for gen in range(args.generations):
        seeds = rng.integers(0, HELD_OUT_SEED, size=args.train_episodes)
        candidates = es.ask()
        costs = [-mean_return(env, LinearPolicy(c), seeds) for c in candidates]
        es.tell(candidates, costs)
        baseline_cost = -mean_return(env, BuiltinPolicy(env), seeds)
        print(f"generation {gen + 1:3d}: best {-min(costs):8.4f}, built-in {-baseline_cost:8.4f} on the same "
              f"episodes ({time.perf_counter() - t0:.0f} s)", flush=True)
    learned = LinearPolicy(es.result.xfavorite)  # the distribution's mean: less noisy than the best sample

    results = {}
    for name, policy in (("built-in", BuiltinPolicy(env)), ("learned residual", learned)):
        _, summary = evaluate(env, policy, args.test_episodes, HELD_OUT_SEED)
        results[name] = summary
        lo, hi = summary["recovered_ci95"]
        print(f"{name:17s} on {args.test_episodes} held-out seeds: return mean {summary['return']['mean']:.4f}; "
              f"recovered {summary['recovered_fraction']:.1%} (95 % {lo:.1%}..{hi:.1%}); "
              f"height loss p95 {summary['alt_loss_m']['p95']:.3f} m; "
              f"tilt p95 {summary['max_tilt_deg']['p95']:.2f} deg; "
              f"recovery p95 {summary['recovery_s']['p95'] or float('nan'):.2f} s; crashed {summary['crashed']}")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"env": ENV_KWARGS, "generations": args.generations, "seed": args.seed,
                                        "weights": learned.w.tolist(), "results": results}, indent=1))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
