#!/usr/bin/env python3
"""The study's Tables 5, 6, 7 and 9 through the simulator: launch at 55, 55.5, ..., 60 m/s
from hover50 and tabulate displacement, velocity, energy and acceleration along the
launch axis at t = 0..10 s, beside the study's closed form, for the chosen recoil model.

  python tools/sweep.py --spawn --model thesis
  python tools/sweep.py --spawn --model momentum --json
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from sitl import thesis_equations as thesis
from sitl.analysis.link_study import on_truth
from sitl.analysis.sweep import QUANTITIES, run_sweep
from sitl.mavlink.client import ClientError, add_link_arguments, vehicle_session
from sitl.physics import recoil

CLOSED_FORM = {
    "displacement_m": ("Table 5", thesis.table_displacement),
    "velocity_mps": ("Table 6", thesis.table_velocity),
    "energy_j_per_kg": ("Table 7", thesis.table_energy),
    "acceleration_mps2": ("Table 9", lambda v, t: thesis.table_acceleration(v)),
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_link_arguments(ap)
    ap.add_argument("--model", choices=recoil.names(), default="thesis")
    ap.add_argument("--window", type=float, default=0.0, help="thesis model open-loop window, s (0: vehicle's)")
    ap.add_argument("--seconds", type=int, default=10, help="how long after each launch (default 10)")
    ap.add_argument("--velocities", default="55:60:0.5", help="FROM:TO:STEP in m/s (default 55:60:0.5)")
    ap.add_argument("--vehicle", default=None, help="vehicle of a --spawn'ed simulator (default: thesis, the "
                                                    "study's, with the thesis model; default otherwise)")
    ap.add_argument("--json", action="store_true", help="print one JSON object on the last line")
    args = ap.parse_args(argv)
    try:
        lo, hi, step = (float(x) for x in args.velocities.split(":"))
        if not (step > 0 and hi >= lo):
            raise ValueError
    except ValueError:
        ap.error("--velocities must be FROM:TO:STEP with STEP > 0 and TO >= FROM")
    if not 1 <= args.seconds <= 120:
        ap.error("--seconds must be 1..120")
    velocities = [round(lo + i * step, 6) for i in range(int(round((hi - lo) / step)) + 1)]
    t0 = time.monotonic()
    try:
        vehicle = args.vehicle or ("thesis" if args.model == "thesis" else "default")
        with vehicle_session(args.connect, ["--scenario", "hover50", "--vehicle", vehicle], args.speedup) as client:
            with on_truth(client):  # the tables are the physics', not the estimate's
                res = run_sweep(client, velocities, args.model, args.seconds, args.window)
    except ClientError as exc:
        print(f"sweep: {exc}", file=sys.stderr)
        return 1
    print(f"launches from hover50, {args.model} model, read from the simulator's truth (the vehicle flies "
          "on it: AHRS_EKF_TYPE 10); each cell: simulator (study's closed form)")
    for q in QUANTITIES:
        name, fn = CLOSED_FORM[q]
        print(f"\n{q} (cf. the study's {name})")
        print("   t" + "".join(f"{'v=' + format(v, 'g'):>17}" for v in velocities))
        for row in res.tables[q]:
            t = row[0]
            cells = "".join(f"{'refused':>17}" if x is None else f"{x:9.2f}({fn(v, t):6.1f})"
                            for x, v in zip(row[1:], velocities))
            print(f"{t:4.0f}{cells}")
    if res.refused:
        print(f"\nrefused: {res.refused}")
    print(f"\n{len(velocities)} launches in {time.monotonic() - t0:.1f} s wall.  The study's tables follow "
          "a = f_vel/5 from rest; the simulator's thesis model is its Eq. 48-50 with gravity, and its "
          "vehicle reaches the ground within the 10 s window.")
    if args.json:
        print(json.dumps({"model": args.model, "velocities_mps": velocities, "times_s": res.times_s,
                          "tables": res.tables, "refused": {str(k): v for k, v in res.refused.items()}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
