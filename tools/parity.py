#!/usr/bin/env python3
"""Hold every answer of ours against the real ArduCopter's, to the same message in the same state.

Starts ArduCopter SITL (``--reference PATH``: on its own ``--model quad`` with ArduPilot's
``copter.parm``) and ``sitl``, each on private loopback ports at the same speed-up, drives each
through the same scripted conversation with pymavlink (identity, streams, parameters, commands in
three states, arming and mode refusals, the mission/fence/rally protocols, MAVLink FTP,
QGroundControl's connect) and compares answer by answer.  Writes ``parity.md`` and
``parity.json`` to ``--out`` (default ``parity/``); ``--json`` prints the summary as one JSON line.

  python tools/parity.py --reference ../shared/ardupilot/arducopter

Exit status 0 when every difference is one the kept list explains (sitl/parity/kept.py), 1 when
one is unexplained, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from sitl.backends.arducopter import copter_defaults, find_arducopter
from sitl.parity.report import markdown
from sitl.parity.run import run, save


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reference", type=Path, default=None,
                    help="the ArduCopter SITL binary (default: $ARDUCOPTER, or arducopter on PATH)")
    ap.add_argument("--copter-parm", type=Path, default=None,
                    help="ArduPilot's copter.parm (default: beside the binary, or $ARDUCOPTER_DEFAULTS)")
    ap.add_argument("--out", type=Path, default=Path("parity"), help="where the report goes (default parity/)")
    ap.add_argument("--speedup", type=float, default=10.0, help="both vehicles' speed-up (default 10)")
    ap.add_argument("--json", action="store_true", help="print the summary as one JSON object on the last line")
    args = ap.parse_args(argv)
    binary = args.reference or find_arducopter()
    if binary is None or not binary.is_file():
        print("parity: no ArduCopter SITL binary (give --reference PATH or set $ARDUCOPTER)", file=sys.stderr)
        return 2
    if not 1.0 <= args.speedup <= 50.0:
        print("parity: --speedup must be 1..50", file=sys.stderr)
        return 2
    t0 = time.monotonic()
    result = run(binary, args.copter_parm or copter_defaults(binary), args.speedup,
                 say=lambda s: print(f"{time.monotonic() - t0:7.1f} s  {s}", flush=True))
    md, js = save(result, args.out)
    text = markdown(result.findings, result.meta)
    print(text.split("\n## ")[0])
    print(f"report: {md} and {js}; {len(result.unexplained)} unexplained difference(s); "
          f"{time.monotonic() - t0:.0f} s")
    if args.json:
        from sitl.parity.compare import summary
        print(json.dumps({"summary": summary(result.findings), "meta": result.meta,
                          "unexplained": [f.as_dict() for f in result.unexplained]}, default=str))
    return 1 if result.unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
