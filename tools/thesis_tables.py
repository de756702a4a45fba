#!/usr/bin/env python3
"""Reproduce the study's Tables 4-9 from its closed forms, beside the printed values.

For each table: the computed value, the printed value and their deviation.
Table 7's t = 7 s row is flagged: it does not follow from its neighbours (an
erratum of the study).  Then the study's bisection verdicts, and the minimum
launch velocity found by a standard bisection on the same bracket [50, 60].

``--json`` prints one JSON object on the last line (keys table4, table8,
table5, table6, table7, table9, min_launch_velocity_mps).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from sitl import thesis_equations as thesis
from sitl.analysis.reproduction import (
    TABLE7_ERRATUM_T_S,
    iteration_table,
    load_printed,
    min_velocity_root,
    reproduce,
    time_table,
)

DEFAULT_PRINTED = Path(__file__).resolve().parent.parent / "tests" / "data" / "thesis_tables.json"


def _print_iterations(title: str, t) -> None:
    print(f"\n{title}")
    print(f"{'it':>3} {'v_r (m/s)':>11} {'computed':>11} {'printed':>11} {'deviation':>10}")
    for r, p in zip(t.rows, t.printed):
        print(f"{r[0]:3d} {r[1]:11.5f} {r[2]:11.5f} {p[2]:11.5f} {r[2] - p[2]:10.1e}")
    print(f"max |deviation| {t.max_deviation():.1e} (printed to 5 decimals); verdict: "
          f"{t.bisection.message}")


def _print_time_table(t) -> None:
    print(f"\n{t.name}: {t.title}; each cell: computed, then computed − printed "
          f"(tolerance ±{t.tolerance:g})")
    print("   t" + "".join(f"{'v_r=' + format(v, '.1f'):>14}" for v in t.velocities))
    for r, p in zip(t.rows, t.printed):
        cells = "".join(f"{a:8.2f}{a - b:+6.2f}" for a, b in zip(r[1:], p[1:]))
        flag = ""
        if t.name == "table7" and r[0] == TABLE7_ERRATUM_T_S:
            flag = "  <- erratum: 3-25 too high, off its neighbours and ε = g h0 + v²/2"
        print(f"{r[0]:4.0f}{cells}{flag}")
    bad = t.rows_out_of_tolerance()
    print("rows outside tolerance: " + (", ".join(f"t = {x:g} s" for x in bad) if bad else "none"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--printed", type=Path, default=DEFAULT_PRINTED,
                    help="JSON transcription of the printed tables (default: tests/data/thesis_tables.json)")
    ap.add_argument("--json", action="store_true", help="print one JSON object on the last line")
    args = ap.parse_args(argv)
    try:
        printed = load_printed(args.printed)
    except (OSError, ValueError) as exc:
        print(f"cannot read {args.printed}: {exc}", file=sys.stderr)
        return 2

    print("The study's closed forms against its printed tables "
          f"(m_q = {thesis.M_Q_KG:g} kg, m_r = {thesis.M_R_KG:g} kg, h0 = {thesis.H0_M:g} m)")
    _print_iterations("Table 4: bisection of f_vel = 0.87 v_q0 (Eq. 64), rule 'thesis'",
                      iteration_table("table4_velocity_bisection", thesis.f_vel, printed))
    _print_iterations("Table 8: bisection of f_acc = -4.91 - 0.75 v_q0 (Eq. 65), rule 'thesis'",
                      iteration_table("table8_acceleration_bisection", thesis.f_acc, printed))
    for key in ("table5", "table6", "table7", "table9"):
        _print_time_table(time_table(key, printed))
    root = min_velocity_root(printed)
    print(f"\nMinimum launch velocity (v_q0² = 0), rule 'standard' on the same bracket: {root.message}; "
          f"closed form √2943 = {thesis.min_launch_velocity():.4f} m/s (the study: '≈ 55 m/s')")
    print("Tables 5, 6, 9 follow a = f_vel(v_r)/5 from rest, Table 7 ε = g·h0 + v²/2 in J/kg; "
          "neither follows from Eq. 55 or 61.")
    if args.json:
        print(json.dumps(reproduce(printed)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
