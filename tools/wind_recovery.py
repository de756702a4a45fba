#!/usr/bin/env python3
"""Launch recovery in wind and turbulence: a table over seeds, and the figure in docs/world.md.

Socket-free, through the Simulation API on the simulator's own clock (the same
physics, autopilot and estimator as ``sitl``): hover at 50 m in GUIDED, wind set
by ArduPilot's SIM_* parameters, settle, launch, and follow the horizontal
distance from the launch point and the tilt for ``--seconds``.

  python tools/wind_recovery.py                       # the table
  python tools/wind_recovery.py --plot docs/img       # and the figure
  python tools/wind_recovery.py --velocity 60 --wind 6 --turbulence 2 --seeds 10
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

from sitl.autopilot.launch_sequence import tilt_deg
from sitl.config import load_vehicle
from sitl.runtime.simulation import Simulation

SETTLE_S = 10.0


def fly(velocity_mps: float, wind_mps: float, turbulence_mps: float, seed: int, seconds: float,
        model: str = "momentum", noise: bool = False) -> dict:
    """One launch; the trace (t, distance from the launch point, tilt) and the launch report."""
    cfg = load_vehicle("default")
    sim = Simulation(cfg.vehicle, scenario="hover50", param_overrides=cfg.param_overrides, seed=seed)
    for name, value in (("SIM_WIND_SPD", wind_mps), ("SIM_WIND_DIR", 0.0), ("SIM_WIND_TURB", turbulence_mps)):
        sim.params.set(name, value)
    if noise:
        for name, value in (("SIM_ACC1_RND", 0.3), ("SIM_GYR1_RND", 0.5), ("SIM_BARO_RND", 0.1),
                            ("SIM_GPS1_NOISE", 0.3)):
            sim.params.set(name, value)
    sim.run_for(SETTLE_S)
    p0 = sim.state.pos_ned_m
    out = sim.launch(velocity_mps, model=model)
    if not out.accepted:
        raise SystemExit(f"wind_recovery: launch refused: {out.reason}")
    trace = []
    for i in range(int(seconds * 100)):
        sim.run_for(0.01)
        s = sim.state
        trace.append(((i + 1) * 0.01, math.dist(s.pos_ned_m, p0), tilt_deg(s.q_wxyz)))
    report = out.report
    assert report is not None  # an accepted launch has its report
    sim.run_until(lambda _sim: report.complete, 60.0)
    return {"trace": trace, "report": report, "crashed": sim.crashed}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--velocity", type=float, default=60.0, help="rocket velocity, m/s (default 60)")
    ap.add_argument("--wind", type=float, default=6.0, help="SIM_WIND_SPD, m/s from the north (default 6)")
    ap.add_argument("--turbulence", type=float, default=2.0, help="SIM_WIND_TURB, m/s (default 2)")
    ap.add_argument("--seeds", type=int, default=5, help="seeds per case (default 5)")
    ap.add_argument("--seconds", type=float, default=6.0, help="trace length after the launch (default 6)")
    ap.add_argument("--plot", type=Path, default=None, metavar="DIR", help="write wind_recovery.png there")
    args = ap.parse_args(argv)
    if not (0 < args.velocity <= 500 and 0 <= args.wind <= 100 and 0 <= args.turbulence <= 20):
        ap.error("--velocity 0..500, --wind 0..100, --turbulence 0..20")
    if not (1 <= args.seeds <= 100 and 1 <= args.seconds <= 60):
        ap.error("--seeds 1..100, --seconds 1..60")
    cases = [("calm", 0.0, 0.0, False), (f"wind {args.wind:g} m/s", args.wind, 0.0, False),
             (f"wind {args.wind:g} + turbulence {args.turbulence:g} m/s", args.wind, args.turbulence, False),
             (f"wind {args.wind:g} + turbulence {args.turbulence:g} m/s, noisy sensors", args.wind,
              args.turbulence, True)]
    print(f"momentum launch at {args.velocity:g} m/s from a 50 m hover, {args.seeds} seeds per case")
    print(f"{'case':52} {'recovered':>9} {'recovery s (median, max)':>25} {'max drift m':>11} {'max tilt':>8}")
    traces = {}
    for label, wind, turb, noise in cases:
        runs = [fly(args.velocity, wind, turb, seed, args.seconds, noise=noise) for seed in range(1, args.seeds + 1)]
        traces[label] = runs[0]["trace"]
        rec = [r["report"].recovery_time_s for r in runs if r["report"].recovery_time_s is not None]
        rec_txt = f"{statistics.median(rec):.2f}, {max(rec):.2f}" if rec else "-"
        drift = max(r["report"].max_drift_m for r in runs)
        tilt = max(r["report"].max_tilt_deg for r in runs)
        crashes = sum(r["crashed"] for r in runs)
        print(f"{label:52} {len(rec):>4}/{len(runs):<4} {rec_txt:>25} {drift:11.2f} {tilt:7.1f}°"
              + (f"  ({crashes} crashed)" if crashes else ""))
    if args.plot is not None:
        try:
            import matplotlib
        except ImportError:
            print("--plot needs matplotlib: pip install -e '.[plot]'", file=sys.stderr)
            return 2
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
        for label, trace in traces.items():
            t = [x[0] for x in trace]
            ax1.plot(t, [x[1] for x in trace], label=label)
            ax2.plot(t, [x[2] for x in trace], label=label)
        ax1.set_ylabel("distance from launch point (m)")
        ax2.set_ylabel("tilt (deg)")
        ax2.set_xlabel("time after the launch (s)")
        ax1.set_title(f"Momentum launch at {args.velocity:g} m/s from a 50 m hover (seed 1)")
        ax1.legend(fontsize=8)
        ax1.grid(alpha=0.3)
        ax2.grid(alpha=0.3)
        args.plot.mkdir(parents=True, exist_ok=True)
        path = args.plot / "wind_recovery.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
