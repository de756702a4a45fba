#!/usr/bin/env python3
"""Soak run: an hour of simulated flight as fast as possible (missions, launches, resets in
a loop), resident memory and step time sampled every simulated minute; prints the samples
and a summary (``--json``: one object on the last line).

  python tools/soak.py                # one simulated hour
  python tools/soak.py --sim-minutes 5
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sitl.analysis.soak import soak

MISSION = Path(__file__).resolve().parent.parent / "mission_files" / "square_40m_survey.waypoints"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim-minutes", type=float, default=60.0, help="simulated minutes (default 60)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if not args.sim_minutes > 0:
        ap.error("--sim-minutes must be positive")
    rep = soak(args.sim_minutes * 60.0, str(MISSION))
    print(f"{'sim min':>8} {'RSS MB':>8} {'µs/step':>8}")
    for t, rss, us in rep.samples:
        print(f"{t / 60:8.1f} {rss:8.1f} {us:8.2f}")
    s = rep.summary()
    print(f"{s['sim_s'] / 60:.1f} simulated minutes in {s['wall_s']:.1f} s: {s['cycles']} cycles, "
          f"{s['missions_completed']} missions flown, {s['launches']} launches; RSS {s['rss_mb_first']} -> "
          f"{s['rss_mb_last']} MB (max {s['rss_mb_max']}); {s['us_per_step_first_half']} -> "
          f"{s['us_per_step_second_half']} µs/step")
    if args.json:
        print(json.dumps(s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
