"""Quiet flight in C (sitl/runtime/_quiet.c) against the Python loop: the same floats, bit for bit.

Two simulations with the same seed fly the same script, one with every tick in
Python (``batch_ticks = False``, the reference) and one batching its quiet
ticks in C; after every chunk of steps everything a ground station, the
estimator, the controllers and the launch report hold must be equal, not close.
"""

from __future__ import annotations

import collections

import pytest

from sitl.autopilot.modes import ModeId
from sitl.config import load_vehicle
from sitl.runtime import quiet
from sitl.runtime.simulation import Simulation

pytestmark = pytest.mark.skipif(quiet.ENGINE != "c", reason="the C loop is not built")

NOISY_WINDY = {"SIM_WIND_SPD": 6.0, "SIM_WIND_DIR": 250.0, "SIM_WIND_TURB": 1.0, "SIM_GYR1_RND": 0.5,
               "SIM_ACC1_RND": 0.2, "SIM_BARO_RND": 0.1, "SIM_MAG_RND": 5.0, "SIM_GPS1_NOISE": 0.3}


def _pair(vehicle: str = "default", params: dict | None = None, seed: int = 11):
    cfg = load_vehicle(vehicle)
    sims = []
    for batch in (False, True):
        sim = Simulation(cfg.vehicle, scenario="hover50", param_overrides=cfg.param_overrides, seed=seed)
        sim.batch_ticks = batch
        for k, v in (params or {}).items():
            sim.params.set(k, v)
        sims.append(sim)
    return sims


def _snapshot(sim: Simulation) -> tuple:
    ap = sim.autopilot
    assert ap is not None
    m = sim.launch_monitor
    return (sim.t_us, sim.state, sim.throttle, sim.battery, sim.world.wind_ned_mps, sim._next_control_us,
            sim._monitor_due_us, sim.sensors.last, sim.sensors.last_baro, tuple(sim.sensors._history),
            sim.sensors._buf_i, ap.now_us, ap.state, ap.battery, ap.last_target, ap.recovery_point, ap.mode_id,
            tuple(ap.estimator.x), ap.estimator.omega, ap.estimator.accel_ned, tuple(ap.estimator._history),
            ap.estimator._baro_innov, ap.land_detector.landed, ap.land_detector.since_us,
            ap.launch.phase, ap.launch.inside_since_us, ap.launch.recovery_time_s, tuple(ap.cascade._pid_state),
            ap.cascade.saturated, ap.cascade.last_collective_n, ap.cascade.desired_q_wxyz,
            None if m is None else m.report.as_dict(), None if m is None else m._hold_start_us,
            [str(e) for e in sim.events._items])


def _fly_both(sims, seconds: float, chunk: int = 37, at: dict | None = None) -> collections.Counter:
    """Step both in chunks (an odd size, so batches end mid-tick); ``at``: {step index: action(sim)}.
    Returns how many steps ran in C."""
    ref, fast = sims
    used = collections.Counter()
    fly = quiet.fly

    def counting(sim, n):
        progressed, ran = fly(sim, n)
        used["steps in C"] += ran
        return progressed, ran

    steps = int(seconds * 1e6 / ref.dt_us)
    done = 0
    quiet.fly = counting
    try:
        while done < steps:
            for when, action in (at or {}).items():
                if done <= when < done + chunk:
                    for s in sims:
                        action(s)
            ref.step(chunk)
            fast.step(chunk)
            done += chunk
            assert _snapshot(ref) == _snapshot(fast), f"the loops differ after {done} steps"
    finally:
        quiet.fly = fly
    used["steps"] = done
    return used


def _launch(v: float, **kw):
    def act(sim: Simulation) -> None:
        assert sim.launch(v, **kw).accepted
    return act


def test_a_noisy_windy_hover_launch_and_recovery_are_the_same_floats():
    sims = _pair(params=NOISY_WINDY)
    used = _fly_both(sims, 6.0, at={1500: _launch(60.0, model="momentum", recoil_fraction=0.05)})
    ref = sims[0]
    assert ref.launch_monitor is not None and ref.launch_monitor.report.recovery_time_s is not None
    # Most of the flight is quiet: the C loop flew most steps (the rest: GPS ticks, 10 Hz checks, the launch).
    assert used["steps in C"] > 0.7 * used["steps"]


def test_the_thesis_model_on_the_truth_is_the_same_floats():
    # The thesis vehicle flies on the truth (AHRS_EKF_TYPE 10); its launch holds the motors open-loop.
    sims = _pair("thesis", {"SIM_WIND_SPD": 3.0, "SIM_WIND_DIR": 90.0})
    used = _fly_both(sims, 4.0, at={500: _launch(57.0, model="thesis", thesis_window_s=0.5)})
    assert used["steps in C"] > 0.5 * used["steps"]


def test_a_guided_line_and_a_landing_are_the_same_floats():
    sims = _pair(params={"SIM_WIND_SPD": 4.0, "SIM_WIND_DIR": 10.0, "SIM_WIND_TURB": 0.5})

    def goto(sim: Simulation) -> None:
        assert sim.commands.goto((20.0, -10.0, -45.0)).ok

    def land(sim: Simulation) -> None:
        assert sim.commands.set_mode(ModeId.LAND).ok

    used = _fly_both(sims, 14.0, at={300: goto, 9000: land})
    ref = sims[0]
    assert abs(ref.state.pos_ned_m[0] - 20.0) < 1.5 and used["steps in C"] > 0.4 * used["steps"]


def test_why_not_names_what_keeps_a_tick_in_python():
    sim = _pair()[1]

    def to_tick(t_us: int) -> None:
        """Step to the first control tick at or after ``t_us`` (the run is seeded: the same ticks each time)."""
        while sim.t_us < t_us or sim.t_us < sim._next_control_us:
            sim.step(1)

    to_tick(303_000)
    assert sim.t_us == 303_000 and quiet.why_not(sim) is None  # between the 5 Hz GPS and the 10 Hz checks
    to_tick(400_000)
    assert sim.t_us == 400_000 and quiet.why_not(sim) == "a GPS solution or a 10 Hz check is due"
    assert sim.commands.set_mode(ModeId.LOITER).ok
    assert quiet.why_not(sim) == "mode LOITER"
    sim.batch_ticks = False
    assert quiet.why_not(sim) == "off"


def test_a_study_run_is_the_same_row_with_quiet_flight_or_without(monkeypatch):
    # The dispersion set-up, the main workload: the rocket not flown step by step
    # (fly_rocket_in_step False), a stop on the very step the vehicle's report is final
    # (step(until=)), then the rocket's coast to its impact.  One study run each way.
    from sitl.config import load_vehicle as load
    from sitl.study.runs import run_one
    from sitl.study.spec import parse_study

    study = parse_study({"name": "q", "runs": 1, "seed": 5, "settle_s": 0.5, "max_duration_s": 8.0,
                         "launch": {"velocity_mps": 70.0, "model": "momentum", "recoil_fraction": 0.06},
                         "environment": {"wind_speed_mps": 6.0, "wind_from_deg": 40.0, "turbulence_mps": 1.0},
                         "params": {"SIM_GYR1_RND": 0.5, "SIM_ACC1_RND": 0.2}}, "<test>")
    cfg = load("default")
    steps_in_c = collections.Counter()
    fly = quiet.fly

    def counting(sim, n):
        progressed, ran = fly(sim, n)
        steps_in_c["steps"] += ran
        return progressed, ran

    monkeypatch.setattr(quiet, "fly", counting)
    monkeypatch.setattr(quiet, "ENGINE", "off")  # a new Simulation's batch_ticks follows it
    python_row = run_one(study, cfg, 0, 0)
    assert steps_in_c["steps"] == 0
    monkeypatch.setattr(quiet, "ENGINE", "c")
    c_row = run_one(study, cfg, 0, 0)
    assert steps_in_c["steps"] > 1000  # most of the settle and the recovery's hold ran in C
    assert python_row["recovered"] and python_row["rocket_impact_n_m"] is not None
    assert python_row == c_row


def test_the_constant_blocks_are_declared_once_by_name():
    """_quiet_layouts.h's X-macros and quiet_layouts.py name the same fields in the same order (quiet.py
    refuses a build that differs); a block is packed by name, so a missing or stray field is an error."""
    from sitl.runtime import quiet, quiet_layouts
    if quiet.ENGINE == "c":
        from sitl.runtime._quiet import LAYOUTS
        assert dict(LAYOUTS) == quiet_layouts.LAYOUTS
    assert [len(quiet_layouts.LAYOUTS[k]) for k in ("sensors", "land", "launch", "guided", "estimator", "battery",
                                                   "monitor")] == \
        [17, 5, 10, 19, 32, 35, 15]
    values = dict.fromkeys(quiet_layouts.LAND, 2.0)
    assert quiet_layouts.pack("land", values) == (2.0,) * 5
    with pytest.raises(KeyError, match="missing \\['time_s'\\]"):
        quiet_layouts.pack("land", {k: v for k, v in values.items() if k != "time_s"})
    with pytest.raises(KeyError, match="unknown \\['time_ms'\\]"):
        quiet_layouts.pack("land", dict(values, time_ms=1.0))
    # the estimator names its state's fields as the block does (pack would refuse any other name)
    from sitl.autopilot.estimator import QUIET_FIELDS, QUIET_X_NAMES
    assert QUIET_X_NAMES == quiet_layouts.ESTIMATOR[1:15] and QUIET_FIELDS == quiet_layouts.ESTIMATOR
