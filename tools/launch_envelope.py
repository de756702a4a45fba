#!/usr/bin/env python3
"""Go/no-go launch envelope: the probability of a safe launch over a grid of swept quantities.

  python tools/launch_envelope.py tools/studies/envelope_j360.yaml --out runs/envelope_j360
  python tools/launch_envelope.py STUDY.yaml --out DIR --target 0.99 --workers 2 --json

A dispersion study (the same file format and engine as tools/dispersion.py, on Dask)
whose ``sweep`` gives the grid: the first swept key is the x axis, the second the y
axis, a third makes one panel per value.  Each cell's launches are judged safe when
the vehicle recovers without a crash and the rocket lands inside ``range:
{radius_m: R}`` around home (see sitl.study.runs.is_safe); with ``stop_when:
{ci_width: W}`` a cell stops once its Wilson 95 % interval is that narrow, so the
runs go where the answer is uncertain.  Writes DIR/envelope.csv, envelope.json (the
table, the verdicts at --target, the runs early stopping saved), envelope.png, and
the study's runs.parquet and summary.json.  Resumable: rerun into the same DIR and
only what is missing runs.  Exit status: 0 done, 2 a bad study file or arguments, 130
stopped by Ctrl-C (what finished is kept), 1 the cluster failed.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

from sitl.study.tool_setup import add_cluster_options, check_cluster_options, open_study, study_extra_missing


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", type=Path, help="the study file (YAML) with a sweep")
    add_cluster_options(ap)
    ap.add_argument("--target", type=float, default=0.99, help="the probability of a safe launch to reach (0.99)")
    ap.add_argument("--no-plots", action="store_true", help="skip the figure")
    ap.add_argument("--json", action="store_true", help="print envelope.json's content on the last line")
    args = ap.parse_args(argv)
    if not 0.0 < args.target < 1.0:
        ap.error("--target must be a probability between 0 and 1")
    check_cluster_options(ap, args)
    if study_extra_missing("launch_envelope"):
        return 2
    from sitl.analysis.envelope import envelope_table, runs_saved
    from sitl.study.dask_runner import MixedEngines, run_study, summarize
    from sitl.study.spec import Study

    def one_to_three_axes(study: Study) -> str | None:
        n = len(study.sweep)
        return None if 1 <= n <= 3 else f"sweep: an envelope needs one to three swept keys, got {n}"

    opened = open_study("launch_envelope", args.study, args.out, check=one_to_three_axes)
    if opened is None:
        return 2
    study, cfg, store = opened
    axes = list(study.sweep)
    cells = len(study.points())
    print(f"envelope '{study.name}': {cells} cells of at most {study.runs} runs"
          + (f", each stopping once its 95 % interval is {study.stop_ci_width:g} wide" if study.stop_ci_width else "")
          + (f"; range {study.range_radius_m:g} m around home" if study.range_radius_m else "; no range"), flush=True)
    status, workers, done, wall_s, engines = 0, 0, 0, 0.0, None
    try:
        workers, done, wall_s, engines = run_study(study, cfg, store, args.workers, args.scheduler)
    except KeyboardInterrupt:
        status = 130
    except (OSError, TimeoutError, MixedEngines) as exc:
        print(f"\nlaunch_envelope: the cluster failed: {exc}", file=sys.stderr)
        status = 1
    table_rows = store.assemble()
    rows = table_rows.to_pylist() if table_rows is not None else []
    store.write_summary(summarize(study, table_rows, workers, wall_s, done, engines))
    if status:
        if status == 130:
            print(f"launch_envelope: stopped; {len(rows)} runs kept in {args.out} (rerun to finish)", file=sys.stderr)
        return status
    table = envelope_table(study.points(), rows, args.target)
    saved = runs_saved(table, study.stop_ci_width) if study.stop_ci_width else None
    result = {"name": study.name, "target": args.target, "axes": axes, "range_radius_m": study.range_radius_m,
              "ci_width": study.stop_ci_width, "runs_done_now": done, "wall_s": wall_s, "cells": table,
              "runs_saved": saved}
    (args.out / "envelope.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    with (args.out / "envelope.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(table[0]))
        writer.writeheader()
        writer.writerows(table)
    print(f"{done} runs now in {wall_s:.1f} s on {workers} worker(s); {len(rows)} runs in all")
    for r in table:
        cell = ", ".join(f"{k.split('.')[-1]}={r[k]:g}" if isinstance(r[k], float) else f"{k}={r[k]}" for k in axes)
        frac = "-" if r["safe_fraction"] is None else f"{r['safe_fraction']:.3f}"
        print(f"  {cell}: safe {frac} [{r['ci_low']:.3f}, {r['ci_high']:.3f}] of {r['runs']} runs: {r['verdict']}")
    if saved is not None:
        print(f"early stopping: {saved['runs_used']} runs; a fixed count giving every cell a "
              f"{study.stop_ci_width:g}-wide interval needs {saved['fixed_design_runs']} ({saved['saved']} more)")
    if not args.no_plots:
        try:
            from sitl.analysis.plots import envelope_figure
        except ImportError:
            print("the figure needs matplotlib: pip install -e '.[plot]' (or --no-plots)", file=sys.stderr)
        else:
            print(f"wrote {envelope_figure(study.name, table, axes, args.target, args.out)}")
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
