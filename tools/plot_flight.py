#!/usr/bin/env python3
"""Plot a flight from its .tlog: position, velocity, attitude, energy, acceleration over
time and the ground track with the rocket's trajectory (the analogues of the study's
Figs. 7-10 and 15-16).  PNGs go to --out (default: beside the log).

  python tools/plot_flight.py flight.tlog --out plots/
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("tlog", type=Path, help="a .tlog written by sitl --tlog or tools/log_telemetry.py")
    ap.add_argument("--out", type=Path, default=None, help="directory for the PNGs")
    ap.add_argument("--sysid", type=int, default=1, help="the vehicle's system id (default 1)")
    args = ap.parse_args(argv)
    if not args.tlog.is_file():
        print(f"plot_flight: {args.tlog}: no such file", file=sys.stderr)
        return 2
    try:
        from sitl.analysis.plots import flight_figures
    except ImportError:
        print("plot_flight needs matplotlib: pip install -e '.[plot]'", file=sys.stderr)
        return 2
    from sitl.analysis.flight_log import FlightLog
    log = FlightLog(args.tlog, args.sysid)
    if log.count("LOCAL_POSITION_NED") == 0:
        print(f"plot_flight: {args.tlog}: no LOCAL_POSITION_NED from system {args.sysid}", file=sys.stderr)
        return 1
    for p in flight_figures(log, args.out or args.tlog.parent, args.tlog.stem):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
