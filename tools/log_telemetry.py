#!/usr/bin/env python3
"""Record telemetry from a live simulator: a .tlog plus CSV files per topic (attitude,
position, energy, launch report, rocket, status texts), with a live one-line status.
Stops on Ctrl-C or after --duration wall seconds and prints a summary.

  python tools/log_telemetry.py --connect udpin:127.0.0.1:14550 --out logs/ --duration 60
  python tools/log_telemetry.py --spawn --scenario hover50 --launch 60 --duration 5
"""

from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from sitl.analysis.telemetry_logger import TelemetryLogger
from sitl.mavlink.client import ClientError, add_link_arguments, vehicle_session
from sitl.physics import recoil


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_link_arguments(ap, default_speedup="1")
    ap.add_argument("--scenario", choices=("ground", "hover50"), default="hover50", help="for --spawn")
    ap.add_argument("--launch", type=float, default=None, metavar="V", help="launch at V m/s once connected")
    ap.add_argument("--launch-model", choices=("vehicle", *recoil.names()), default="vehicle",
                    help="recoil model for --launch (default: the vehicle's)")
    ap.add_argument("--out", type=Path, default=Path("telemetry"), help="directory for the files")
    ap.add_argument("--tlog", type=Path, default=None, help="the .tlog (default OUT/flight.tlog)")
    ap.add_argument("--duration", type=float, default=None, help="wall seconds (default: until Ctrl-C)")
    args = ap.parse_args(argv)
    if args.duration is not None and args.duration <= 0:
        ap.error("--duration must be positive")
    stop = {"now": False}
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    try:
        with vehicle_session(args.connect, ["--scenario", args.scenario], args.speedup) as client:
            logger = TelemetryLogger(client, args.out, args.tlog or args.out / "flight.tlog")
            if args.launch is not None:
                code = recoil.code_of(args.launch_model)
                print(f"launch at {args.launch:g} m/s: MAV_RESULT {client.launch(args.launch, code)}")
            status = (lambda s: print("\r" + s, end="", flush=True)) if sys.stdout.isatty() else None
            summary = logger.run(args.duration, status, lambda: stop["now"])
    except ClientError as exc:
        print(f"log_telemetry: {exc}", file=sys.stderr)
        return 1
    print()
    span = "" if summary.first_s is None or summary.last_s is None else \
        f", {summary.last_s - summary.first_s:.1f} s of vehicle time"
    print(f"{summary.messages} messages in {summary.wall_s:.1f} s{span}; files in {args.out}:")
    for name, n in summary.rows.items():
        print(f"  {name}.csv: {n} rows")
    top = sorted(summary.by_type.items(), key=lambda kv: -kv[1])[:8]
    print("  most frequent: " + ", ".join(f"{k} {v}" for k, v in top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
