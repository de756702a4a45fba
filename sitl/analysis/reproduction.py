"""The study's Tables 4-9 computed from its closed forms, beside the printed values.

Table 4 and 8 are the study's bisection (rule ``thesis``) on Eq. 64 and 65;
Tables 5, 6, 7 and 9 are the constant-acceleration closed forms that match them
(see :mod:`sitl.thesis_equations`).  The printed values come from a JSON transcription of
the thesis (``tests/data/thesis_tables.json``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from sitl import thesis_equations as thesis
from sitl.analysis.bisection import BisectionResult, bisect

#: Tolerances the reproduction is held to (the tables' rounding; the "reproduced" column of docs/thesis.md).
TIME_TABLE_TOLERANCE = {"table5": 0.08, "table6": 0.08, "table7": 0.6, "table9": 0.08}
#: Table 7's row that does not follow from its neighbours (an erratum of the study).
TABLE7_ERRATUM_T_S = 7.0

_TIME_TABLES: dict[str, tuple[str, Callable[[float, float], float], str]] = {
    "table5": ("table5_displacement_m", thesis.table_displacement, "displacement δx (m)"),
    "table6": ("table6_velocity_mps", thesis.table_velocity, "velocity (m/s)"),
    "table7": ("table7_energy_printed_as_joules", thesis.table_energy,
               "specific energy g·h0 + v²/2 (J/kg; printed as J)"),
    "table9": ("table9_acceleration_mps2", lambda v, t: thesis.table_acceleration(v),
               "acceleration (m/s²)"),
}


def load_printed(path: str | Path) -> dict[str, Any]:
    """The transcription of the thesis's tables."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


@dataclass
class IterationTable:
    """Table 4 or 8: the study's bisection rows, computed and printed."""

    name: str
    bisection: BisectionResult
    rows: list[list[float]]          # [iteration, v_r, value] (value NaN where f is undefined)
    printed: list[list[float]]

    def max_deviation(self) -> float:
        return max(abs(r[2] - p[2]) for r, p in zip(self.rows, self.printed))


@dataclass
class TimeTable:
    """Table 5, 6, 7 or 9: values at t = 0..10 s for v_r = 55..60 m/s."""

    name: str
    title: str
    velocities: list[float]
    rows: list[list[float]]          # [t, value per v_r]
    printed: list[list[float]]
    tolerance: float

    def deviations(self) -> list[list[float]]:
        return [[r[0], *(a - b for a, b in zip(r[1:], p[1:]))] for r, p in zip(self.rows, self.printed)]

    def rows_out_of_tolerance(self) -> list[float]:
        return [d[0] for d in self.deviations() if max(abs(x) for x in d[1:]) > self.tolerance]


def iteration_table(name: str, fn: Callable[[float], object], printed: dict[str, Any]) -> IterationTable:
    """The study's bisection of ``fn`` on its bracket, as Table 4 / 8 lists it."""
    p = printed["parameters"]["bisection"]
    res = bisect(fn, float(p["lower"]), float(p["upper"]), float(p["tolerance"]), rule="thesis")
    rows = [[it.iteration, it.midpoint, math.nan if it.value is None else it.value] for it in res.iterations]
    return IterationTable(name, res, rows, printed[name]["rows"])


def time_table(key: str, printed: dict[str, Any]) -> TimeTable:
    """One of Tables 5, 6, 7, 9 from its closed form."""
    source, fn, title = _TIME_TABLES[key]
    table = printed[source]
    velocities = [float(v) for v in table["rocket_launch_velocities_mps"]]
    times = [float(r[0]) for r in table["rows"]]
    return TimeTable(key, title, velocities, thesis.table_rows(fn, velocities, times), table["rows"],
                     TIME_TABLE_TOLERANCE[key])


def min_velocity_root(printed: dict[str, Any]) -> BisectionResult:
    """Rule ``standard`` on v_q0² over the study's bracket: the minimum launch velocity."""
    p = printed["parameters"]["bisection"]
    return bisect(thesis.v_q0_squared, float(p["lower"]), float(p["upper"]), float(p["tolerance"]),
                  rule="standard")


def reproduce(printed: dict[str, Any]) -> dict[str, Any]:
    """Every table, computed, in the ``--json`` layout of ``tools/thesis_tables.py``."""
    t4 = iteration_table("table4_velocity_bisection", thesis.f_vel, printed)
    t8 = iteration_table("table8_acceleration_bisection", thesis.f_acc, printed)
    out: dict[str, Any] = {"table4": t4.rows, "table8": t8.rows}
    for key in ("table5", "table6", "table7", "table9"):
        t = time_table(key, printed)
        out[key] = {"rocket_velocities_mps": t.velocities, "rows": t.rows}
    out["min_launch_velocity_mps"] = min_velocity_root(printed).root
    return out
