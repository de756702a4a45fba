"""The tools against a simulator they start themselves, over real UDP on 127.0.0.1."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from helpers.paths import MISSIONS, ROOT
from helpers.mavproxy import MavProxy

from sitl.analysis.reproduction import load_printed
from sitl.autopilot.mission.files import load_mission_file

pytestmark = pytest.mark.e2e
TOOLS = ROOT / "tools"
PRINTED = load_printed(ROOT / "tests" / "data" / "thesis_tables.json")


def _tool(name: str, *args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(TOOLS / name), *args], capture_output=True, text=True,
                          timeout=timeout)


def _json(r: subprocess.CompletedProcess) -> dict:
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("function,table", [("velocity", "table4_velocity_bisection"),
                                            ("acceleration", "table8_acceleration_bisection")])
def test_bisection_through_the_link_reproduces_the_studys_table(function, table):
    d = _json(_tool("bisect_velocity.py", "--spawn", "--function", function, "--json"))
    rows = PRINTED[table]["rows"]
    its = d["iterations"]
    assert d["rule"] == "thesis" and len(its) == 24 == len(rows)
    for it, (n, v, f) in zip(its, rows):
        assert it["iteration"] == n
        assert it["rocket_velocity_mps"] == pytest.approx(v, abs=1e-5)
        assert it["value"] == pytest.approx(f, rel=0.005)  # exact trigonometry against 0.87
    assert d["root_mps"] is None and d["converged"] is False
    assert its[-1]["upper"] == 60.0  # walked to the upper bound


def test_min_velocity_through_the_link():
    d = _json(_tool("bisect_velocity.py", "--spawn", "--function", "min-velocity", "--json"))
    assert d["rule"] == "standard" and d["converged"]
    assert d["root_mps"] == pytest.approx(54.2494, abs=1e-3)


def test_standard_rule_refuses_the_bracket_through_the_link():
    r = _tool("bisect_velocity.py", "--spawn", "--function", "velocity", "--rule", "standard", "--json")
    d = _json(r)
    assert d["root_mps"] is None and d["iterations"] == []
    assert "no sign change on [50, 60]" in r.stdout


def test_bisection_plots(tmp_path):
    r = _tool("bisect_velocity.py", "--spawn", "--function", "min-velocity", "--tol", "1e-2",
              "--plot", str(tmp_path))
    assert r.returncode == 0, r.stderr
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 4 and all(p.startswith("min-velocity_") for p in pngs)


@pytest.mark.parametrize("mission", sorted(p.name for p in MISSIONS.glob("*.waypoints"))
                         + sorted(p.name for p in MISSIONS.glob("*.plan")))
def test_every_mission_file_flies_to_completion(mission):
    items = load_mission_file(MISSIONS / mission)
    d = _json(_tool("run_mission.py", "--spawn", str(MISSIONS / mission), "--json"))
    assert d["completed"] and d["landed_distance_from_home_m"] < 1.0
    flown = [i.seq for i in items if i.seq > 0]
    assert d["items_reached"] == flown
    if "launch" in mission:
        assert d["launch"]["LR_VR"] == pytest.approx(60.0) and d["launch"]["LR_RECOV"] > 0


def test_run_mission_reports_a_bad_file_with_status_2(tmp_path):
    bad = tmp_path / "bad.waypoints"
    bad.write_text("QGC WPL 110\n0\t1\t0\t16\t0\n")
    r = _tool("run_mission.py", "--spawn", str(bad))
    assert r.returncode == 2 and "expected 12 fields" in r.stderr


def test_mavproxy_accepts_every_waypoints_file():
    from sitl.mavlink.client import free_udp_port, spawn_simulator
    port = free_udp_port()
    sp = spawn_simulator([], port=port, speedup="1")
    mp = MavProxy(port)
    try:
        mp.expect("Detected vehicle 1:1")
        for f in sorted(MISSIONS.glob("*.waypoints")):
            mp.send(f"wp load {f}")
            mp.expect("MISSION_ACK: TYPE_MISSION: ACCEPTED")
    finally:
        mp.close()
        sp.stop()
        sp.assert_clean()
        sp.discard_log()


def test_log_telemetry_and_plot_flight(tmp_path):
    out = tmp_path / "log"
    r = _tool("log_telemetry.py", "--spawn", "--launch", "60", "--duration", "3", "--speedup", "4",
              "--out", str(out))
    assert r.returncode == 0, r.stderr
    for name in ("attitude", "position", "energy", "launch_report", "rocket"):
        lines = (out / f"{name}.csv").read_text().splitlines()
        assert len(lines) > 2, name
    assert "E_TOT" in (out / "energy.csv").read_text()
    r = _tool("plot_flight.py", str(out / "flight.tlog"), "--out", str(tmp_path / "png"))
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "png").glob("*.png"))) == 5


def test_sweep_tabulates_through_the_link():
    d = _json(_tool("sweep.py", "--spawn", "--model", "thesis", "--velocities", "55:60:5", "--seconds", "2",
                    "--json"))
    v = d["tables"]["velocity_mps"]
    vq = [((x * x / 4 - 735.75) ** 0.5) for x in (55, 60)]
    # t = 0: the state jump, cos 30° v_q0 along the launch axis.
    assert v[0][1:] == pytest.approx([0.8660254 * q for q in vq], rel=1e-4)
    # t = 1 s: decelerated by 4.905 + 0.75 v_q0 (the window holds thrust and attitude); the
    # sample nearest to 1 s is within 5 ms of it (100 Hz), i.e. within ~0.05 m/s.
    assert v[1][1:] == pytest.approx([0.8660254 * q - (4.905 + 0.75 * q) for q in vq], abs=0.1)
    e0 = d["tables"]["energy_j_per_kg"][0][1:]
    assert all(x > 490.5 for x in e0)  # 4 kg at 50 m plus the jump's kinetic energy
