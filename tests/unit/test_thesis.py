"""The study reproduced from its closed forms: Tables 4-9 and the bisection rules."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from sitl import thesis_equations as thesis
from sitl.analysis.bisection import bisect
from sitl.analysis.reproduction import (
    TABLE7_ERRATUM_T_S,
    iteration_table,
    load_printed,
    reproduce,
    time_table,
)

DATA = Path(__file__).resolve().parent.parent / "data" / "thesis_tables.json"
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def printed():
    return load_printed(DATA)


@pytest.mark.parametrize("name,fn", [("table4_velocity_bisection", thesis.f_vel),
                                     ("table8_acceleration_bisection", thesis.f_acc)])
def test_iteration_tables_equal_to_the_printed_5_decimals(printed, name, fn):
    t = iteration_table(name, fn, printed)
    assert len(t.rows) == 24 == len(t.printed)
    for (it, v, f), (pit, pv, pf) in zip(t.rows, t.printed):
        assert it == pit
        assert round(v, 5) == pytest.approx(pv, abs=1e-12)
        assert round(f, 5) == pytest.approx(pf, abs=1e-12)
    assert "walked to the upper bound" in t.bisection.message
    assert t.bisection.root is None and not t.bisection.converged


@pytest.mark.parametrize("key", ["table5", "table6", "table9"])
def test_time_tables_within_008(printed, key):
    t = time_table(key, printed)
    assert t.rows_out_of_tolerance() == []
    assert max(abs(x) for row in t.deviations() for x in row[1:]) <= 0.08


def test_table7_within_06_except_the_t7_erratum(printed):
    t = time_table("table7", printed)
    assert t.rows_out_of_tolerance() == [TABLE7_ERRATUM_T_S]
    row7 = next(d for d in t.deviations() if d[0] == TABLE7_ERRATUM_T_S)
    assert all(-25.5 < x < -3.0 for x in row7[1:])  # printed 3-25 too high
    # ε(t) = g h0 + a²t²/2 is convex in t, so ε(7) < (ε(6) + ε(8))/2.  The printed
    # row breaks that in every column: it is the row, not the formula, that is off.
    rows = {r[0]: r[1:] for r in t.printed}
    assert all(e7 > 0.5 * (e6 + e8) for e6, e7, e8 in zip(rows[6], rows[7], rows[8]))
    assert all(e7 < 0.5 * (e6 + e8) for e6, e7, e8 in zip(*(r[1:] for r in t.rows[6:9])))


def test_standard_rule_refuses_the_studys_bracket_and_finds_the_minimum():
    r = bisect(thesis.f_vel, 50, 60, 1e-6, rule="standard")
    assert r.root is None and not r.converged and r.iterations == []
    assert "no sign change on [50, 60]" in r.message
    assert "f(50) = undefined" in r.message and "f(60) = 11.1499" in r.message
    m = bisect(thesis.v_q0_squared, 50, 60, 1e-6, rule="standard")
    assert m.converged and m.root == pytest.approx(54.2494, abs=1e-4)
    assert m.root == pytest.approx(math.sqrt(2943), abs=1e-6)


def test_iteration_records_carry_the_figure_quantities():
    r = bisect(thesis.v_q0_squared, 50, 60, 1e-6, rule="standard")
    for it in r.iterations:
        assert it.width == pytest.approx(10 / 2 ** it.iteration)
        assert it.error_estimate == pytest.approx(it.width / 2)
        assert it.lower <= it.midpoint <= it.upper or it.midpoint in (it.lower, it.upper)
    assert all(it.convergence_ratio == pytest.approx(0.5) for it in r.iterations[2:])


def test_exact_trigonometry_against_the_rounded_coefficients():
    v = 60.0
    vq = thesis.v_q0(v)
    assert vq == pytest.approx(math.sqrt(v * v / 4 - 735.75))
    assert thesis.v_q0(50.0).imag != 0  # complex below the minimum
    assert thesis.x_dot_evaluated(v) / thesis.x_dot_printed(v) == pytest.approx(math.cos(math.radians(30)) / 0.87, rel=1e-12)
    assert thesis.x_ddot_evaluated(v) == pytest.approx(-4.905 - 0.75 * vq, rel=1e-12)
    assert abs(thesis.x_ddot_evaluated(v) / thesis.x_ddot_printed(v) - 1) < 6e-4
    assert thesis.z_ddot_evaluated(v) == pytest.approx(-1.314 - 0.433 * vq, abs=2e-3)
    assert thesis.z_ddot_printed(v) > 0 > thesis.z_ddot_evaluated(v)


def test_thesis_tables_tool_json(printed):
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "thesis_tables.py"), "--json"],
                         capture_output=True, text=True, check=True).stdout
    assert "erratum" in out and "walked to the upper bound" in out
    data = json.loads(out.strip().splitlines()[-1])
    assert data == json.loads(json.dumps(reproduce(printed)))
    assert set(data) == {"table4", "table8", "table5", "table6", "table7", "table9",
                         "min_launch_velocity_mps"}
    assert data["min_launch_velocity_mps"] == pytest.approx(54.2494, abs=1e-4)
    assert [round(r[2], 5) for r in data["table4"]] == [p[2] for p in printed["table4_velocity_bisection"]["rows"]]
