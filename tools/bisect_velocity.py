#!/usr/bin/env python3
"""The study's dichotomy (bisection), run through MAVLink against a live simulator.

For each midpoint c: reset the simulator to hover50 (MAV_CMD_USER_2), launch at c
(MAV_CMD_USER_1), read the quadcopter's response from telemetry, evaluate f(c),
move the bracket.  With the study's rule and bracket the midpoints are those of
its Tables 4 and 8, and the values agree with them within 0.5 % (the study
rounds cos 30 deg to 0.87).

Functions: velocity (Eq. 64), acceleration (Eq. 65), min-velocity (the launch
is accepted or refused: finds 54.2494 m/s), recoil-speed --target X, and
altitude-loss --target X.

Examples:
  python tools/bisect_velocity.py --spawn --function velocity
  python tools/bisect_velocity.py --spawn --function min-velocity --json
  python tools/bisect_velocity.py --connect udpin:127.0.0.1:14550 --function acceleration
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from sitl.analysis.bisection import RULES, bisect
from sitl.analysis.link_study import FUNCTIONS, LaunchProbe, default_rule, on_truth
from sitl.analysis.reproduction import load_printed
from sitl.mavlink.client import ClientError, add_link_arguments, vehicle_session
from sitl.physics import recoil

PRINTED = Path(__file__).resolve().parent.parent / "tests" / "data" / "thesis_tables.json"
TABLES = {"velocity": "table4_velocity_bisection", "acceleration": "table8_acceleration_bisection"}


def _fmt(v):
    return "undefined" if v is None else f"{v:.5f}"


def compare_with_study(function: str, rule: str, lower: float, upper: float, tol: float,
                       iterations) -> list[str]:
    """Lines comparing the midpoints and values with Table 4 or 8 (when comparable)."""
    if function not in TABLES or rule != "thesis" or (lower, upper, tol) != (50.0, 60.0, 1e-6) \
            or not PRINTED.exists():
        return []
    rows = load_printed(PRINTED)[TABLES[function]]["rows"]
    if len(rows) != len(iterations):
        return [f"{len(iterations)} iterations, the study's table has {len(rows)}"]
    mid = max(abs(it.midpoint - r[1]) for it, r in zip(iterations, rows))
    rel = max(abs(it.value / r[2] - 1.0) for it, r in zip(iterations, rows) if it.value is not None)
    ok = mid <= 1e-5 and rel <= 0.005
    return [f"against the study's {TABLES[function].split('_')[0].replace('table', 'Table ')}: midpoints "
            f"within {mid:.1e} m/s, values within {rel * 100:.2f} % "
            f"({'as expected: exact trigonometry against cos 30 = 0.87' if ok else 'NOT within 0.5 %'})"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_link_arguments(ap)
    ap.add_argument("--function", choices=FUNCTIONS, default="velocity")
    ap.add_argument("--rule", choices=RULES, default=None, help="default: thesis for velocity and "
                                                                 "acceleration, standard otherwise")
    ap.add_argument("--lower", type=float, default=50.0)
    ap.add_argument("--upper", type=float, default=60.0)
    ap.add_argument("--tol", type=float, default=1e-6)
    ap.add_argument("--target", type=float, default=None, help="for recoil-speed (m/s) and altitude-loss (m)")
    ap.add_argument("--model", choices=recoil.names(), default=None,
                    help="recoil model (default: thesis for velocity, acceleration, min-velocity)")
    ap.add_argument("--recoil-fraction", type=float, default=0.0, help="momentum model override (0: vehicle's)")
    ap.add_argument("--window", type=float, default=0.0, help="thesis model open-loop window, s (0: vehicle's)")
    ap.add_argument("--vehicle", default=None, help="vehicle of a --spawn'ed simulator (default: thesis, the "
                                                    "study's, with the thesis model; default otherwise)")
    ap.add_argument("--json", action="store_true", help="print one JSON object on the last line")
    ap.add_argument("--plot", type=Path, default=None, metavar="DIR", help="write the study's Figs. 3-6 as PNG")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.lower) and math.isfinite(args.upper) and args.lower < args.upper):
        ap.error("need finite --lower < --upper")
    if not args.tol > 0:
        ap.error("--tol must be positive")
    if args.function in ("recoil-speed", "altitude-loss") and args.target is None:
        ap.error(f"--function {args.function} needs --target")
    rule = args.rule or default_rule(args.function)
    model = args.model or ("thesis" if args.function in ("velocity", "acceleration", "min-velocity")
                           else "momentum")
    if args.plot is not None:
        try:
            import matplotlib  # noqa: F401 - imported only to tell whether matplotlib is installed
        except ImportError:
            print("--plot needs matplotlib: pip install -e '.[plot]'", file=sys.stderr)
            return 2

    def progress(it):
        print(f"\r  iteration {it.iteration:2d}: v_r = {it.midpoint:.5f} m/s, f = {_fmt(it.value)}  ",
              end="", file=sys.stderr, flush=True)

    t0 = time.monotonic()
    try:
        vehicle = args.vehicle or ("thesis" if model == "thesis" else "default")
        with vehicle_session(args.connect, ["--scenario", "hover50", "--vehicle", vehicle], args.speedup) as client:
            probe = LaunchProbe(client, args.function, model, args.target or 0.0,
                                recoil_fraction=args.recoil_fraction, window_s=args.window)
            print(f"bisection of '{args.function}' through MAVLink ({model} model), rule '{rule}', "
                  f"[{args.lower:g}, {args.upper:g}], tolerance {args.tol:g}; read from the simulator's "
                  "truth (SIM_STATE, the launch report; the vehicle flies on it: AHRS_EKF_TYPE 10)")
            with on_truth(client):  # the study measures the physics, not the estimate
                result = bisect(probe, args.lower, args.upper, args.tol, rule, progress=progress)
            print(file=sys.stderr)
    except ClientError as exc:
        print(f"bisect_velocity: {exc}", file=sys.stderr)
        return 1
    wall_s = time.monotonic() - t0

    print(f"{'it':>3} {'v_r (m/s)':>11} {'f':>11} {'lower':>11} {'upper':>11} {'width':>9} "
          f"{'ratio':>6} {'error':>9}")
    for it in result.iterations:
        ratio = "" if it.convergence_ratio is None else f"{it.convergence_ratio:.3f}"
        print(f"{it.iteration:3d} {it.midpoint:11.5f} {_fmt(it.value):>11} {it.lower:11.5f} {it.upper:11.5f} "
              f"{it.width:9.2e} {ratio:>6} {it.error_estimate:9.2e}")
    print(f"verdict: {result.message}")
    for line in compare_with_study(args.function, rule, args.lower, args.upper, args.tol, result.iterations):
        print(line)
    print(f"{probe.evaluations} launches through the link in {wall_s:.2f} s wall (simulator start included)")
    if args.plot is not None:
        from sitl.analysis.plots import bisection_figures
        for path in bisection_figures(result, args.function, args.plot):
            print(f"wrote {path}")
    if args.json:
        print(json.dumps({
            "function": args.function, "rule": rule, "model": model,
            "iterations": [{"iteration": it.iteration, "rocket_velocity_mps": it.midpoint, "value": it.value,
                            "lower": it.lower, "upper": it.upper} for it in result.iterations],
            "root_mps": result.root, "converged": result.converged, "message": result.message,
            "wall_s": round(wall_s, 3), "launches": probe.evaluations}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
