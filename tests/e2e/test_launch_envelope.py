"""tools/launch_envelope.py end to end: a real local Dask cluster, early stopping, resuming."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import yaml
from helpers.paths import ROOT

pytestmark = pytest.mark.e2e

STUDY = {
    "name": "envelope-e2e", "runs": 80, "seed": 11, "vehicle": "default", "scenario": "hover50",
    "max_duration_s": 10, "settle_s": 0.5, "batch": 10,
    "launch": {"velocity_mps": 60.0, "model": "momentum"},
    "faults": {"speed_sd_pct": 5.0, "pointing_sd_deg": 2.0, "misfire": 0.05},
    "range": {"radius_m": 200.0},
    "stop_when": {"ci_width": 0.09},
    "sweep": {"launch.velocity_mps": [40.0, 62.0, 120.0], "environment.wind_speed_mps": [0.0, 6.0]},
}


def _envelope(study_path, out, workers):
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "launch_envelope.py"), str(study_path), "--out",
                           str(out), "--workers", str(workers), "--target", "0.9", "--json"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1]), proc.stdout


def test_the_envelope_stops_plain_cells_early_resumes_and_does_not_depend_on_the_workers(tmp_path):
    study = tmp_path / "envelope.yaml"
    study.write_text(yaml.safe_dump(STUDY))
    env, text = _envelope(study, tmp_path / "a", workers=2)
    cells = {(c["launch.velocity_mps"], c["params.SIM_WIND_SPD"]): c for c in env["cells"]}
    assert len(cells) == 6 and (tmp_path / "a" / "envelope.png").exists() and (tmp_path / "a" / "envelope.csv").exists()
    # 40 m/s lands about 120 m out (safe), 120 m/s about 370 m out (outside the 200 m range): plain answers,
    # stopped after the 40 runs a 0.09-wide interval needs at 0 or 1; 62 m/s lands near the edge and runs on.
    for wind in (0.0, 6.0):
        assert cells[(40.0, wind)]["verdict"] == "go" and cells[(40.0, wind)]["runs"] < 80
        assert cells[(120.0, wind)]["verdict"] == "no-go" and cells[(120.0, wind)]["safe_fraction"] < 0.2   # misfires
        edge = cells[(62.0, wind)]
        assert 0.0 < edge["safe_fraction"] < 1.0 and edge["runs"] > cells[(40.0, wind)]["runs"]
    saved = env["runs_saved"]
    assert saved["runs_used"] == sum(c["runs"] for c in cells.values()) < 6 * 80
    assert saved["fixed_design_runs"] > saved["runs_used"]
    # Misfires happen, are counted as fired and as safe (nothing left the vehicle).
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert sum(p["faults"].get("misfire", 0) for p in summary["points"]) > 0
    # Rerun into the same directory: nothing runs, the same envelope.
    again, text = _envelope(study, tmp_path / "a", workers=2)
    assert again["runs_done_now"] == 0 and again["cells"] == env["cells"]
    # One worker instead of two: the same runs in every cell (each cell's batches run in order).
    one, _ = _envelope(study, tmp_path / "b", workers=1)
    assert [(c["runs"], c["safe"]) for c in one["cells"]] == [(c["runs"], c["safe"]) for c in env["cells"]]


def test_a_bad_envelope_study_is_refused_with_the_file_and_key(tmp_path):
    bad = dict(STUDY, faults={"misfyre": 0.1}, stop_when={"ci_width": 2.0})
    study = tmp_path / "bad.yaml"
    study.write_text(yaml.safe_dump(bad))
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "launch_envelope.py"), str(study), "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "faults.misfyre: unknown fault (did you mean 'misfire'?)" in proc.stderr and str(study) in proc.stderr
    assert "stop_when.ci_width: expected an interval width between 0 and 1, got 2.0" in proc.stderr
