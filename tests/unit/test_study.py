"""Dispersion studies without a cluster: the study file, sampling, seeds, one run, the store, the statistics."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from sitl.config import load_vehicle
from sitl.study.runs import OUTCOMES, run_batch, run_one
from sitl.study.spec import Quantity, StudyError, parse_quantity, parse_study, run_seed
from sitl.study.store import ResultStore, StoreError
from sitl.study.summary import impact_statistics, point_summary, spread, wilson

SMALL = {"name": "small", "runs": 4, "seed": 7, "vehicle": "default", "max_duration_s": 5, "batch": 2,
         "launch": {"velocity_mps": {"normal": [60.0, 2.0]}, "model": "momentum",
                    "recoil_fraction": {"uniform": [0.03, 0.08]}},
         "environment": {"wind_speed_mps": {"uniform": [0.0, 5.0]}, "wind_from_deg": {"uniform": [0, 360]}},
         "params": {"SIM_GYR1_RND": 0.5},
         "sweep": {"launch.velocity_mps": [50, 70]}}


def _draws(q: Quantity, n=40_000):
    rng = np.random.default_rng(1)
    return np.array([q.sample(rng) for _ in range(n)])


def test_each_distribution_has_its_moments():
    p: list[str] = []
    u = _draws(parse_quantity({"uniform": [2.0, 6.0]}, "x", p))
    assert u.min() >= 2.0 and u.max() <= 6.0
    assert u.mean() == pytest.approx(4.0, abs=0.03) and u.var() == pytest.approx(16 / 12, rel=0.03)
    n = _draws(parse_quantity({"normal": [60.0, 1.5]}, "x", p))
    assert n.mean() == pytest.approx(60.0, abs=0.03) and n.std() == pytest.approx(1.5, rel=0.02)
    t = _draws(parse_quantity({"truncnormal": [0.0, 1.0, -1.0, 2.0]}, "x", p))
    ref = stats.truncnorm(-1.0, 2.0)
    assert t.min() >= -1.0 and t.max() <= 2.0
    assert t.mean() == pytest.approx(ref.mean(), abs=0.02) and t.std() == pytest.approx(ref.std(), rel=0.02)
    c = _draws(parse_quantity({"choice": [1, 2, 3]}, "x", p), 30_000)
    assert {1.0, 2.0, 3.0} == set(c) and all(abs(np.mean(c == v) - 1 / 3) < 0.015 for v in (1, 2, 3))
    assert parse_quantity(5, "x", p) == Quantity("const", (5.0,)) and not p


def test_a_runs_inputs_do_not_depend_on_the_order_runs_are_drawn_in():
    s = parse_study(SMALL, "small.yaml")
    forward = [s.inputs(p, r) for p in range(2) for r in range(4)]
    backward = [s.inputs(p, r) for p in reversed(range(2)) for r in reversed(range(4))][::-1]
    assert forward == backward
    assert len({run_seed(7, p, r) for p in range(3) for r in range(1000)}) == 3000
    assert s.inputs(0, 0)["launch.velocity_mps"] == 50 and s.inputs(1, 3)["launch.velocity_mps"] == 70
    assert s.inputs(0, 0)["params.SIM_WIND_SPD"] != s.inputs(0, 1)["params.SIM_WIND_SPD"]


def test_bad_study_files_name_the_key():
    bad = dict(SMALL, runz=3, launch={"velocity_mps": {"normall": [1, 2]}, "model": "gun"},
               environment={"wind_sped_mps": 3, "SIM_WND_SPD": 1}, params={"SIM_GYR1_RND": {"uniform": [2, 1]}})
    with pytest.raises(StudyError) as e:
        parse_study(bad, "bad.yaml")
    text = str(e.value)
    for needle in ("bad.yaml: runz: unknown key (did you mean 'runs'?)",
                   "launch.velocity_mps: unknown distribution 'normall' (did you mean 'normal'?)",
                   "launch.model: must be among",
                   "environment.wind_sped_mps: unknown key (did you mean 'wind_speed_mps'?)",
                   "environment.SIM_WND_SPD: unknown parameter SIM_WND_SPD (did you mean 'SIM_WIND_SPD'?)",
                   "params.SIM_GYR1_RND: uniform needs lo <= hi"):
        assert needle in text, text


def test_a_run_is_a_function_of_its_indices():
    s = parse_study(SMALL, "small.yaml")
    cfg = load_vehicle("default")
    a = run_one(s, cfg, 1, 2)
    b = run_batch(s, cfg, 1, 2, 2)["rows"][0]
    assert a == b
    assert a["launched"] and a["recovered"] and not a["crashed"] and set(OUTCOMES) <= set(a)
    # A launch along the nose at ~70 m/s from 50 m: the rocket lands ahead, in the vehicle's heading (north).
    assert a["rocket_impact_n_m"] > 100 and abs(a["rocket_impact_e_m"]) < 0.2 * a["rocket_impact_n_m"]
    assert a["rocket_range_m"] == pytest.approx(math.hypot(a["rocket_impact_n_m"], a["rocket_impact_e_m"]), abs=1.0)


def test_the_store_resumes_and_refuses_another_study(tmp_path):
    s = parse_study(SMALL, "small.yaml")
    store = ResultStore(tmp_path / "out", s)
    store.open()
    assert store.batches() == [(0, 0, 2), (0, 2, 2), (1, 0, 2), (1, 2, 2)] == store.missing()
    store.write_batch(1, 2, [{"point": 1, "run": 3, "x": 1.0}, {"point": 1, "run": 2, "x": 2.0}])
    store.write_batch(0, 0, [{"point": 0, "run": 0, "x": 3.0}, {"point": 0, "run": 1, "x": None}])
    assert store.missing() == [(0, 2, 2), (1, 0, 2)]
    assert [(r["point"], r["run"]) for r in store.assemble().to_pylist()] == [(0, 0), (0, 1), (1, 2), (1, 3)]
    ResultStore(tmp_path / "out", parse_study(dict(SMALL, runs=8), "small.yaml")).open()  # more runs: the same study
    other = parse_study(dict(SMALL, seed=8), "other.yaml")
    with pytest.raises(StoreError, match="holds results of another study"):
        ResultStore(tmp_path / "out", other).open()


def test_statistics_against_a_hand_computation():
    # Wilson, 8 of 10 at 95 %: centre (0.8 + 1.92/10)/(1 + 3.84/10), half-width from the formula.
    z = 1.959963984540054
    lo, hi = wilson(8, 10)
    centre = (0.8 + z * z / 20) / (1 + z * z / 10)
    half = z * math.sqrt(0.8 * 0.2 / 10 + z * z / 400) / (1 + z * z / 10)
    assert (lo, hi) == pytest.approx((centre - half, centre + half))
    assert (lo, hi) == pytest.approx((0.4902, 0.9433), abs=1e-4)  # the textbook values for 8/10
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == pytest.approx(1.0)
    # Every run recovered: the interval holds the observed 1.0 (the hand-written formula gave 1 - 2e-16).
    assert wilson(60, 60)[1] == 1.0 and wilson(0, 60)[0] == 0.0
    assert spread([1.0, 2.0, 3.0, 4.0, None]) == {"p50": 2.5, "p95": pytest.approx(3.85), "max": 4.0}
    imp = impact_statistics([0.0, 2.0, 4.0, None], [0.0, 2.0, -2.0, 5.0])
    assert imp["points"] == 3 and imp["mean_ne_m"] == pytest.approx([2.0, 0.0])
    # Covariance by hand (n - 1 = 2): var n = (4 + 0 + 4)/2, var e = (0 + 4 + 4)/2, cov = (0 + 0 - 4)/2.
    np.testing.assert_allclose(imp["cov_ne_m2"], [[4.0, -2.0], [-2.0, 4.0]])
    # Distances from (2, 0): 2, 2, 2.83 → median 2.
    assert imp["cep50_m"] == pytest.approx(2.0)
    rows = [{"launched": True, "recovered": True, "recovery_s": 1.0, "alt_loss_m": 0.1, "max_tilt_deg": 10.0,
             "rocket_impact_n_m": 1.0, "rocket_impact_e_m": 0.0},
            {"launched": True, "recovered": False, "crashed": True, "recovery_s": None, "alt_loss_m": 50.0,
             "max_tilt_deg": 90.0, "rocket_impact_n_m": 3.0, "rocket_impact_e_m": 0.0},
            {"launched": False, "recovered": False}]
    p = point_summary(0, {}, 3, rows)
    assert p["completed"] == 3 and p["launched"] == 2 and p["recovered_fraction"] == 0.5 and p["crashed"] == 1
    assert p["recovery_s"]["max"] == 1.0 and p["alt_loss_m"]["max"] == 50.0


def test_the_studys_rocket_step_lands_where_a_fine_step_does():
    """finish_rocket at the study's 20 ms step against 1 ms: a 200 m/s shot in an 8 m/s wind
    (about 1 km of flight) lands within a centimetre, far below any study's dispersion."""
    from sitl.runtime.simulation import Simulation
    from sitl.study.runs import ROCKET_DT_S

    impacts = []
    for dt_s in (0.001, ROCKET_DT_S):
        sim = Simulation(load_vehicle("default").vehicle, scenario="hover50", seed=3)
        sim.fly_rocket_in_step = False
        sim.params.set("SIM_WIND_SPD", 8.0)
        sim.params.set("SIM_WIND_DIR", 250.0)
        sim.run_for(0.2)
        assert sim.launch(200.0, model="momentum").accepted
        sim.run_for(0.1)
        rocket = sim.finish_rocket(dt_s, 600.0)
        assert rocket is not None and not rocket.in_flight and rocket.pos_ned_m[2] == 0.0
        impacts.append(rocket.pos_ned_m)
    fine, coarse = impacts
    assert math.hypot(fine[0], fine[1]) > 500.0
    assert math.hypot(coarse[0] - fine[0], coarse[1] - fine[1]) < 0.01
