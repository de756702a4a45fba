"""Study files with faults, a range and early stopping; the early-stopping schedule; the envelope table."""

from __future__ import annotations

import pytest

from sitl.analysis.envelope import envelope_table, fixed_runs_for_width, runs_saved, verdict
from sitl.config import load_vehicle
from sitl.study.early_stop import EarlyStop
from sitl.study.runs import is_safe, run_one
from sitl.study.spec import StudyError, parse_study

BASE = {"name": "s", "runs": 40, "seed": 3, "batch": 10, "launch": {"velocity_mps": 60.0}}


def test_faults_range_and_stop_when_parse_into_parameters_and_settings():
    s = parse_study({**BASE, "faults": {"misfire": 0.1, "pointing_sd_deg": {"uniform": [0.5, 2.0]}},
                     "range": {"radius_m": 300}, "stop_when": {"ci_width": 0.05},
                     "sweep": {"faults.cato": [0.0, 0.5]}}, "x.yaml")
    assert s.quantities["params.SIM_LNCH_MISF"].args == (0.1,) and s.quantities["params.SIM_LNCH_PNT"].varies
    assert s.sweep == {"params.SIM_LNCH_CATO": (0.0, 0.5)}
    assert s.range_radius_m == 300.0 and s.stop_ci_width == 0.05
    # The range decides rows, so it is part of the fingerprint; early stopping only decides which run.
    assert s.fingerprint() != parse_study({**BASE, "faults": {"misfire": 0.1, "pointing_sd_deg": {"uniform": [0.5, 2.0]}},
                                           "range": {"radius_m": 301}, "stop_when": {"ci_width": 0.05},
                                           "sweep": {"faults.cato": [0.0, 0.5]}}, "x.yaml").fingerprint()


def test_bad_faults_ranges_and_widths_are_named_with_the_file_and_key():
    with pytest.raises(StudyError) as err:
        parse_study({**BASE, "faults": {"hangfire": 0.1}, "range": {"radius": 3}, "stop_when": {"ci_width": 0}},
                    "bad.yaml")
    text = str(err.value)
    assert "bad.yaml: faults.hangfire: unknown fault (did you mean 'hang_fire'?)" in text
    assert "bad.yaml: range: expected {radius_m: number}" in text
    assert "bad.yaml: stop_when.ci_width: expected an interval width between 0 and 1, got 0" in text


def test_a_run_records_its_fault_and_whether_it_was_safe():
    cfg = load_vehicle("default")
    s = parse_study({**BASE, "faults": {"misfire": 1.0}, "range": {"radius_m": 300}}, "x.yaml")
    row = run_one(s, cfg, 0, 0)
    assert row["fired"] and not row["launched"] and row["fault"] == "misfire" and row["safe"] is True
    s = parse_study({**BASE, "range": {"radius_m": 100}}, "x.yaml")
    row = run_one(s, cfg, 0, 0)
    assert row["launched"] and row["recovered"] and row["in_range"] is False and row["safe"] is False
    assert row["impact_sigma"] is not None and row["impact_sigma"] < 1.0
    assert is_safe({"fired": False}) is None and is_safe({"fired": True, "crashed": True}) is False


def test_early_stopping_runs_each_point_in_order_until_its_interval_is_narrow():
    s = parse_study({**BASE, "runs": 100, "stop_when": {"ci_width": 0.15}, "sweep": {"launch.velocity_mps": [40, 80]}},
                    "x.yaml")
    batches = [(p, f, 10) for p in range(2) for f in range(0, 100, 10)]
    plan = EarlyStop(s, batches)
    kept: dict = {}
    assert plan.next_batch(0, lambda p, f: kept.get((p, f))) == (0, 0, 10)
    # point 0: every launch safe; point 1: half of them
    done = {0: 0, 1: 0}
    for point, safe_every in ((0, 1), (1, 2)):
        batch = plan.next_batch(point, lambda p, f: kept.get((p, f)))
        while batch is not None:
            rows = [{"point": point, "fired": True, "safe": i % safe_every == 0} for i in range(10)]
            plan.take(batch, rows)
            done[point] += 1
            batch = plan.next_batch(point, lambda p, f: kept.get((p, f)))
    # 1.0 is known to 0.15 after 30 runs (Wilson: 3.84 / (n + 3.84)); a half needs all 100 and is not yet
    assert done == {0: 3, 1: 10} and plan.stopped == {0}
    # A resumed plan walks the kept batches and stops at the same place without running one.
    kept = {(0, f): [{"point": 0, "fired": True, "safe": True}] * 10 for f in (0, 10, 20, 30)}
    again = EarlyStop(s, batches)
    assert again.next_batch(0, lambda p, f: kept.get((p, f))) is None and again.runs_used()[0] == 30


def test_the_envelope_table_gives_verdicts_and_the_runs_a_fixed_design_would_need():
    assert (verdict(0.995, 1.0, 0.99), verdict(0.5, 0.98, 0.99), verdict(0.9, 0.995, 0.99)) == ("go", "no-go", "open")
    rows = [{"point": 0, "fired": True, "safe": True}] * 40 + [{"point": 1, "fired": True, "safe": i < 50}
                                                                for i in range(100)]
    table = envelope_table([{"x": 1.0}, {"x": 2.0}], rows, 0.9)
    assert [(t["x"], t["runs"], t["verdict"]) for t in table] == [(1.0, 40, "go"), (2.0, 100, "no-go")]
    # at a half, a 0.1-wide 95 % interval takes 381 runs (1.96^2 / 0.1^2, less the Wilson correction)
    assert fixed_runs_for_width(table, 0.1) == pytest.approx(381, abs=3)
    assert runs_saved(table, 0.1) == {"runs_used": 140, "fixed_design_runs": 2 * fixed_runs_for_width(table, 0.1),
                                      "saved": 2 * fixed_runs_for_width(table, 0.1) - 140}
