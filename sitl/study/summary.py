"""The statistics of a study's runs, per study point: what ``summary.json`` holds.

* ``recovered_fraction`` of the launched runs, with the Wilson score interval at
  95 % (z = 1.959964), which stays inside [0, 1] and is honest at 0 % and 100 %;
* ``recovery_s``, ``alt_loss_m``, ``max_tilt_deg``: median, 95th percentile
  (numpy's linear interpolation) and maximum over the runs that have a value;
* ``rocket_impact``: the mean impact point (north, east; m from home), the
  sample covariance (n − 1), and ``cep50_m``, the median distance of the impact
  points from their mean (the circular error probable about the mean point);
* ``safe_fraction`` of the fired launches (:func:`sitl.study.runs.is_safe`: no crash,
  recovered, the rocket inside the study's range) with its Wilson interval, the
  launch ``faults`` seen (by kind), and ``impact_sigma``: where each rocket landed
  in the standard deviations of the impact predicted at ignition.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a proportion (0, 1 for n = 0), from scipy.

    ``z`` is the normal quantile of the confidence level (1.96: 95 %).  scipy's interval
    contains the observed proportion at its ends (all or none recovered), which the formula
    written out here before did not quite: 0.9999999999999998 for 60 of 60.
    """
    if n == 0:
        return (0.0, 1.0)
    from scipy.stats import binomtest, norm
    level = 2.0 * float(norm.cdf(z)) - 1.0
    ci = binomtest(successes, n).proportion_ci(confidence_level=level, method="wilson")
    return (float(ci.low), float(ci.high))


def spread(values: Sequence[float | None]) -> dict[str, float | None]:
    """Median, 95th percentile and maximum of the values that are not None."""
    v = np.array([x for x in values if x is not None and not (isinstance(x, float) and math.isnan(x))], dtype=float)
    if v.size == 0:
        return {"p50": None, "p95": None, "max": None}
    return {"p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)), "max": float(v.max())}


def impact_statistics(north: Sequence[float | None], east: Sequence[float | None]) -> dict[str, Any]:
    """Mean, covariance and CEP50 of the rocket's impact points (runs without one left out)."""
    pts = np.array([(n, e) for n, e in zip(north, east) if n is not None and e is not None], dtype=float)
    if len(pts) == 0:
        return {"points": 0, "mean_ne_m": None, "cov_ne_m2": None, "cep50_m": None}
    mean = pts.mean(axis=0)
    cov = np.cov(pts.T) if len(pts) > 1 else np.zeros((2, 2))
    cep = float(np.median(np.hypot(pts[:, 0] - mean[0], pts[:, 1] - mean[1])))
    return {"points": int(len(pts)), "mean_ne_m": [float(mean[0]), float(mean[1])],
            "cov_ne_m2": [[float(cov[0, 0]), float(cov[0, 1])], [float(cov[1, 0]), float(cov[1, 1])]],
            "cep50_m": cep}


def fault_kind(fault: str | None) -> str:
    """A launch report's fault text → its kind: "none", "misfire", "hang-fire", "cato", "stuck", "short burn",
    "misaligned" or "scatter" (the first that applies)."""
    if not fault:
        return "none"
    first = fault.split(",")[0].split()[0]
    if first in ("misfire", "hang-fire", "cato"):
        return first
    for text, kind in (("stuck", "stuck"), ("burnt short", "short burn"), ("off its axis", "misaligned")):
        if text in fault:
            return kind
    return "scatter"


def safe_statistics(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The fired launches' safe fraction and its Wilson 95 % interval."""
    fired = [r for r in rows if r.get("fired")]
    safe = sum(1 for r in fired if r.get("safe"))
    lo, hi = wilson(safe, len(fired))
    return {"fired": len(fired), "safe": safe, "safe_fraction": safe / len(fired) if fired else None,
            "safe_ci95": [lo, hi]}


def point_summary(point: int, fixed: dict[str, Any], runs: int, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """One study point's statistics from its rows."""
    launched = [r for r in rows if r.get("launched")]
    recovered = sum(1 for r in launched if r.get("recovered"))
    lo, hi = wilson(recovered, len(launched))
    faults: dict[str, int] = {}
    for r in rows:
        if r.get("fired"):
            kind = fault_kind(r.get("fault"))
            faults[kind] = faults.get(kind, 0) + 1
    return {
        **safe_statistics(rows), "faults": faults, "impact_sigma": spread([r.get("impact_sigma") for r in launched]),
        "point": point, "fixed": fixed, "runs": runs, "completed": len(rows), "launched": len(launched),
        "recovered_fraction": recovered / len(launched) if launched else None,
        "recovered_ci95": [lo, hi],
        "crashed": sum(1 for r in launched if r.get("crashed")),
        "recovery_s": spread([r.get("recovery_s") for r in launched]),
        "alt_loss_m": spread([r.get("alt_loss_m") for r in launched]),
        "max_tilt_deg": spread([r.get("max_tilt_deg") for r in launched]),
        "rocket_impact": impact_statistics([r.get("rocket_impact_n_m") for r in launched],
                                           [r.get("rocket_impact_e_m") for r in launched]),
    }
