"""tools/dispersion.py on real Dask clusters on 127.0.0.1: determinism, resume after kill -9, --scheduler."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "dispersion.py"
pytestmark = pytest.mark.e2e

STUDY = {"name": "e2e", "runs": 6, "seed": 11, "vehicle": "default", "max_duration_s": 6, "settle_s": 0.5,
         "batch": 2,
         "launch": {"velocity_mps": {"normal": [60.0, 3.0]}, "model": "momentum",
                    "recoil_fraction": {"uniform": [0.03, 0.3]}},
         "environment": {"wind_speed_mps": {"uniform": [0.0, 6.0]}, "wind_from_deg": {"uniform": [0.0, 360.0]},
                         "turbulence_mps": 1.0},
         "sweep": {"launch.velocity_mps": [50, 90]}}


def _study(tmp_path, **changes):
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump({**STUDY, **changes}))
    return path


def _run(*args, timeout=240):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def _rows(out):
    return pq.read_table(out / "runs.parquet").to_pylist()


def test_same_rows_with_one_or_two_workers_and_a_summary(tmp_path):
    study = _study(tmp_path)
    r1 = _run(study, "--out", tmp_path / "w1", "--workers", 1, "--no-plots", "--json")
    assert r1.returncode == 0, r1.stderr
    r2 = _run(study, "--out", tmp_path / "w2", "--workers", 2, "--json")
    assert r2.returncode == 0, r2.stderr
    a, b = _rows(tmp_path / "w1"), _rows(tmp_path / "w2")
    assert len(a) == 12 and a == b
    assert [(r["point"], r["run"]) for r in a] == [(p, r) for p in range(2) for r in range(6)]
    s = json.loads(r2.stdout.strip().splitlines()[-1])
    assert s["workers"] == 2 and s["completed"] == 12 and len(s["points"]) == 2
    # Which engines ran it, the same on every worker (a mixed cluster is refused), as in this process.
    from sitl.runtime.engine_report import engine_report
    assert s["engines"] == engine_report()
    for p, fixed in zip(s["points"], (50, 90)):
        assert p["fixed"] == {"launch.velocity_mps": fixed} and p["completed"] == 6
        rows = [r for r in a if r["point"] == p["point"]]
        assert p["recovered_fraction"] == sum(r["recovered"] for r in rows) / 6
        lo, hi = p["recovered_ci95"]
        assert 0.0 <= lo <= p["recovered_fraction"] <= hi <= 1.0
    for name in ("runs.csv", "summary.json", "survival.png", "impacts.png", "histograms.png"):
        assert (tmp_path / "w2" / name).exists(), name
    # The same command again does nothing more, and another study is refused in that directory.
    again = _run(study, "--out", tmp_path / "w2", "--workers", 1, "--no-plots")
    assert again.returncode == 0 and "12 kept from before, 0 to run" in again.stdout
    other = _run(_study(tmp_path, seed=12), "--out", tmp_path / "w2", "--no-plots")
    assert other.returncode == 2 and "holds results of another study" in other.stderr


def test_a_study_killed_mid_way_resumes_to_the_same_rows(tmp_path):
    study = _study(tmp_path, runs=10)
    full = _run(study, "--out", tmp_path / "full", "--workers", 1, "--no-plots")
    assert full.returncode == 0, full.stderr
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, str(TOOL), str(study), "--out", str(out), "--workers", "2", "--no-plots"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    end = time.monotonic() + 120
    while time.monotonic() < end and len(list((out / "chunks").glob("*.parquet"))) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the tool and its workers, at once
    proc.wait(30)
    kept = len(list((out / "chunks").glob("*.parquet")))
    assert 3 <= kept < 10, kept
    for f in (out / "chunks").glob("*.parquet"):  # what is there is whole (written beside, then renamed)
        assert pq.read_table(f).num_rows == 2
    resumed = _run(study, "--out", out, "--workers", 2, "--no-plots")
    assert resumed.returncode == 0, resumed.stderr
    # Exactly what was missing ran: the 20 runs (10 chunks of 2) less those kept.
    assert f"{2 * kept} kept from before, {20 - 2 * kept} to run" in resumed.stdout, resumed.stdout
    assert _rows(out) == _rows(tmp_path / "full")


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_existing_cluster_through_scheduler_gives_the_same_rows(tmp_path):
    dask = shutil.which("dask", path=str(Path(sys.executable).parent)) or shutil.which("dask")
    assert dask, "the dask command comes with dask[distributed]"
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    sched = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = None
    try:
        worker = subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard",
                                   "--host", "127.0.0.1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                  env=env)
        study = _study(tmp_path, runs=4)
        remote = _run(study, "--out", tmp_path / "remote", "--scheduler", address, "--no-plots", "--json")
        assert remote.returncode == 0, remote.stderr
        assert json.loads(remote.stdout.strip().splitlines()[-1])["workers"] == 1
        local = _run(study, "--out", tmp_path / "local", "--workers", 1, "--no-plots")
        assert local.returncode == 0, local.stderr
        assert _rows(tmp_path / "remote") == _rows(tmp_path / "local")
    finally:
        for p in (worker, sched):
            if p is not None:
                p.terminate()
                try:
                    p.wait(20)
                except subprocess.TimeoutExpired:
                    p.kill()


def test_bad_study_and_arguments_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nruns: 0\nlaunch: {velocity_mps: {uniform: [1]}}\n")
    r = _run(bad, "--out", tmp_path / "o")
    assert r.returncode == 2 and "runs: an integer 1..1000000" in r.stderr and str(bad) in r.stderr
    assert "launch.velocity_mps: uniform takes a list of 2 values" in r.stderr and "Traceback" not in r.stderr
    r = _run(_study(tmp_path), "--out", tmp_path / "o", "--workers", 0)
    assert r.returncode == 2 and "--workers must be 1..256" in r.stderr
