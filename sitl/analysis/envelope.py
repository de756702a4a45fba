"""A go/no-go envelope from a study: each swept cell's probability of a safe launch.

A cell is a study point (one combination of the swept values).  Its verdict, at a
target probability ``target`` (e.g. 0.99), from the Wilson 95 % interval of its safe
fraction (:func:`sitl.study.summary.safe_statistics`):

* ``go``: the interval's lower end is at or above the target;
* ``no-go``: its upper end is below the target;
* ``open``: the interval holds the target (more runs would decide it).

The table has one row per cell; :func:`runs_saved` compares the runs an early-stopped
study used with a fixed count per cell giving every cell the same interval width.
"""

from __future__ import annotations

import math
from typing import Any

from sitl.study.summary import Z95, safe_statistics


def verdict(lo: float, hi: float, target: float) -> str:
    """``go``, ``no-go`` or ``open`` (see the module docstring)."""
    if lo >= target:
        return "go"
    if hi < target:
        return "no-go"
    return "open"


def envelope_table(points: list[dict[str, Any]], rows: list[dict[str, Any]], target: float) -> list[dict[str, Any]]:
    """One row per cell: its swept values, fired and safe launches, the fraction, its interval, the verdict."""
    by_point: dict[int, list[dict[str, Any]]] = {}
    for r in rows:
        by_point.setdefault(r["point"], []).append(r)
    table = []
    for i, fixed in enumerate(points):
        s = safe_statistics(by_point.get(i, []))
        lo, hi = s["safe_ci95"]
        table.append({"point": i, **fixed, "runs": len(by_point.get(i, [])), "fired": s["fired"], "safe": s["safe"],
                      "safe_fraction": s["safe_fraction"], "ci_low": lo, "ci_high": hi,
                      "verdict": verdict(lo, hi, target) if s["fired"] else "open"})
    return table


def wilson_width(p: float, n: int, z: float = Z95) -> float:
    """The Wilson interval's width at an observed fraction ``p`` of ``n`` runs (the closed form)."""
    return 2.0 * z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / (1.0 + z * z / n)


def fixed_runs_for_width(table: list[dict[str, Any]], width: float) -> int:
    """The runs a fixed design needs in every cell for each cell's interval to be as narrow as ``width``
    at the fractions measured: the most any cell needs (the cell nearest one half decides)."""
    need = 1
    for row in table:
        p = row["safe_fraction"]
        if p is None:
            continue
        lo, hi = 1, 10_000_000   # the width falls with n: bisect for the least n that is narrow enough
        while lo < hi:
            mid = (lo + hi) // 2
            if wilson_width(p, mid) <= width:
                hi = mid
            else:
                lo = mid + 1
        need = max(need, lo)
    return need


def runs_saved(table: list[dict[str, Any]], width: float) -> dict[str, int]:
    """Runs used against the fixed design at the same width (see :func:`fixed_runs_for_width`)."""
    used = sum(r["runs"] for r in table)
    fixed = fixed_runs_for_width(table, width) * len(table)
    return {"runs_used": used, "fixed_design_runs": fixed, "saved": max(0, fixed - used)}
