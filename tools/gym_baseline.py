#!/usr/bin/env python3
"""Score a policy on seeded episodes of the launch-recovery environment (the built-in autopilot by default).

  python tools/gym_baseline.py --episodes 100 --seed 1
  python tools/gym_baseline.py --episodes 100 --seed 1 --json
  python tools/gym_baseline.py --policy mypkg.policies:make --study tools/studies/momentum_wind.yaml
  python tools/gym_baseline.py --env Hover-v0 --episodes 20

Episode i is ``reset(seed=SEED + i)``, so two policies scored with the same --seed meet the same
episodes.  Prints the statistics a dispersion study prints (the recovered fraction with its Wilson
95 % interval, height loss, tilt and recovery time percentiles) and the return.  Exit status: 0
done, 2 bad arguments, a bad study file or a policy that cannot be loaded.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ENVS = ("LaunchRecovery-v0", "Hover-v0")


def _figure(d: dict, key: str, fmt: str) -> str:
    v = d.get(key)
    return "-" if v is None else format(v, fmt)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--env", choices=ENVS, default=ENVS[0], help="the environment (default %(default)s)")
    ap.add_argument("--episodes", type=int, default=100, help="how many episodes (default %(default)s)")
    ap.add_argument("--seed", type=int, default=1, help="the first episode's seed (default %(default)s)")
    ap.add_argument("--policy", default="builtin",
                    help="'builtin' (the autopilot alone) or package.module:factory, called with the env")
    ap.add_argument("--study", type=Path, default=None, help="a study file to draw episodes from")
    ap.add_argument("--episode-s", type=float, default=10.0, help="episode length (s, default %(default)s)")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = ap.parse_args(argv)
    if not 1 <= args.episodes <= 1_000_000:
        ap.error("--episodes must be 1..1000000")
    if not 0 <= args.seed < 2**62:
        ap.error("--seed must be 0..2^62")
    try:
        import gymnasium  # noqa: F401 - imported only to tell whether the gym extra is installed
    except ImportError:
        print("gym_baseline: gymnasium is missing: pip install -e '.[gym]'", file=sys.stderr)
        return 2
    from sitl.errors import ConfigError
    from sitl.gym import HoverEnv, LaunchRecoveryEnv
    from sitl.gym.baseline import evaluate, load_policy
    from sitl.study.spec import StudyError

    cls = LaunchRecoveryEnv if args.env == ENVS[0] else HoverEnv
    try:
        env = cls(str(args.study) if args.study is not None else None, episode_s=args.episode_s)
        policy = load_policy(args.policy, env)
    except (StudyError, ConfigError, ValueError) as exc:
        print(f"gym_baseline: {exc}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    rows, summary = evaluate(env, policy, args.episodes, args.seed)
    wall = time.perf_counter() - t0
    steps = sum(r["steps"] for r in rows)
    summary.update(env=args.env, policy=args.policy, seed=args.seed, episodes=args.episodes,
                   wall_s=wall, steps_per_s=steps / wall if wall > 0 else None)
    frac, (lo, hi) = summary["recovered_fraction"], summary["recovered_ci95"]
    print(f"{args.env}, policy {args.policy}: {args.episodes} episodes from seed {args.seed} "
          f"({steps} steps in {wall:.1f} s)")
    if summary["launched"]:
        print(f"  recovered {'-' if frac is None else f'{frac:.1%}'} of {summary['launched']} launches "
              f"(95 % {lo:.1%}..{hi:.1%}), crashed {summary['crashed']}")
        for key, label, unit in (("alt_loss_m", "height loss", "m"), ("max_tilt_deg", "tilt", "deg"),
                                 ("recovery_s", "recovery", "s")):
            d = summary[key]
            print(f"  {label:12s} p50 {_figure(d, 'p50', '.3f')}  p95 {_figure(d, 'p95', '.3f')}  "
                  f"max {_figure(d, 'max', '.3f')} {unit}")
    ret = summary["return"]
    print(f"  return       mean {_figure(ret, 'mean', '.3f')}  p50 {_figure(ret, 'p50', '.3f')}; "
          f"terminated early {summary['terminated']}")
    if args.json:
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
