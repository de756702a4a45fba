"""One launch of a study, socket-free, and a batch of them (the unit of work a Dask task runs).

A run: the study's vehicle in ``hover50`` with the run's own seed, its sampled
parameters set, ``settle_s`` of hover (the wind takes hold), the launch, then
the simulation until the vehicle's part of the launch report is final
(recovered and held for 1 s, on the ground, or ``max_duration_s``).  The rocket
is then flown on alone to its impact (the vehicle no longer changes anything it
does), which keeps a run to a few simulated seconds.  Everything is a function
of the study and the run's indices (see :mod:`.spec`).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from sitl.config.loader import VehicleConfig
from sitl.runtime.simulation import Simulation
from sitl.study.spec import Study, run_seed

#: The outcome columns of a run, in order (``runs.parquet``).
OUTCOMES = ("fired", "launched", "recovered", "recovery_s", "crashed", "max_tilt_deg", "alt_loss_m", "drift_m",
            "rocket_impact_n_m", "rocket_impact_e_m", "rocket_range_m", "rocket_apogee_m", "rocket_max_speed_mps",
            "fault", "impact_sigma", "in_range", "safe", "sim_s")
#: The rocket alone is integrated with this step (s) once the vehicle is done: its flight is smooth
#: (measured: impact points within 5 mm of a 1 ms step's over a 1 km range; the wind is held over a step).
ROCKET_DT_S = 0.02
ROCKET_MAX_S = 600.0


def apply_inputs(sim: Simulation, inputs: Mapping[str, Any]) -> tuple[float | None, dict[str, Any]]:
    """Set a run's sampled ``params.*`` on ``sim``; returns the launch's velocity (m/s; None without
    ``launch.velocity_mps``) and its other arguments (``launch.*``: model, recoil fraction, ...) for
    :meth:`Simulation.launch`."""
    launch: dict[str, Any] = {}
    for key, value in inputs.items():
        section, _, name = key.partition(".")
        if section == "params":
            # A sampled value is clamped into the parameter's range, as a ground station would refuse
            # the rest; the row keeps what was drawn.
            d = sim.params.definition(name)
            sim.params.set(name, min(max(float(value), d.min), d.max) if not d.integer
                           else float(round(min(max(float(value), d.min), d.max))))
        else:
            launch[name] = str(value) if name == "model" else float(value)
    velocity = launch.pop("velocity_mps", None)
    return (None if velocity is None else float(velocity)), launch


def vehicle_outcome(sim: Simulation) -> dict[str, Any]:
    """The vehicle's part of a run's outcome, from its launch report (not launched: no figures)."""
    monitor = sim.launch_monitor
    if monitor is None:
        return {"launched": False, "recovered": False, "recovery_s": None, "crashed": sim.crashed,
                "max_tilt_deg": None, "alt_loss_m": None, "drift_m": None}
    report = monitor.report
    return {"launched": True, "recovered": report.recovery_time_s is not None, "recovery_s": report.recovery_time_s,
            "crashed": bool(sim.crashed or report.crashed), "max_tilt_deg": report.max_tilt_deg,
            "alt_loss_m": report.max_altitude_loss_m, "drift_m": report.max_drift_m}


def run_one(study: Study, cfg: VehicleConfig, point: int, run: int) -> dict[str, Any]:
    """One launch: the row of ``runs.parquet`` (indices, seed, inputs, outcome)."""
    seed = run_seed(study.seed, point, run)
    inputs = study.inputs(point, run)
    row: dict[str, Any] = {"point": point, "run": run, "seed": seed}
    row.update({k: inputs[k] for k in sorted(inputs)})
    sim = Simulation(cfg.vehicle, scenario=study.scenario, param_overrides=cfg.param_overrides, seed=seed)
    sim.fly_rocket_in_step = False  # nothing sees the rocket before finish_rocket flies it to its impact
    sim.predict_launches = False    # a motor-driven rocket's prediction (90 ms) only if range safety needs it
    velocity, launch = apply_inputs(sim, inputs)
    assert velocity is not None  # the study file requires launch.velocity_mps
    sim.run_for(study.settle_s)
    t0 = sim.t_us
    out = sim.launch(velocity, **launch)
    if not out.accepted:
        row.update({k: None for k in OUTCOMES})
        row.update(fired=False, launched=False, recovered=False, crashed=False, fault="", safe=None, sim_s=0.0)
        return row

    def over() -> bool:
        # The vehicle's part of the report is final (on its very step); or the rocket never left
        # (a misfire, or a hang-fire whose late ignition is no longer due).
        m = sim.launch_monitor
        return m.vehicle_done if m is not None else not sim.ignition_pending

    sim.step(-(-int(study.max_duration_s * 1e6) // sim.dt_us), until=over)
    monitor = sim.launch_monitor
    rocket = sim.finish_rocket(ROCKET_DT_S, ROCKET_MAX_S) if monitor is not None else None
    impact = rocket.pos_ned_m if rocket is not None and not rocket.in_flight else None
    row.update(vehicle_outcome(sim))
    row.update(fired=True, fault=out.fault if monitor is None else monitor.report.fault, sim_s=(sim.t_us - t0) * 1e-6)
    if monitor is not None:
        report = monitor.report
        p0 = report.launch_pos_ned_m
        prediction = monitor.prediction
        row.update(
            rocket_impact_n_m=None if impact is None else impact[0],
            rocket_impact_e_m=None if impact is None else impact[1],
            rocket_range_m=None if impact is None else math.hypot(impact[0] - p0[0], impact[1] - p0[1]),
            rocket_apogee_m=report.rocket_apogee_m,  # a motor-driven rocket's (None: ballistic)
            rocket_max_speed_mps=report.rocket_max_speed_mps,
            impact_sigma=None if impact is None or prediction is None
            else prediction.mahalanobis(impact[0], impact[1]),
        )
    else:
        row.update(rocket_impact_n_m=None, rocket_impact_e_m=None, rocket_range_m=None, rocket_apogee_m=None,
                   rocket_max_speed_mps=None, impact_sigma=None)
    in_range = None
    if study.range_radius_m is not None and impact is not None:
        home = sim.autopilot.home_ned if sim.autopilot is not None else (0.0, 0.0, 0.0)
        in_range = math.hypot(impact[0] - home[0], impact[1] - home[1]) <= study.range_radius_m
    row["in_range"] = in_range
    row["safe"] = is_safe(row)
    return row


def is_safe(row: Mapping[str, Any]) -> bool | None:
    """A fired launch was safe: the vehicle did not crash and recovered (or the rocket never left
    it), and the rocket, if it flew, came down inside the range.  None for a launch not fired."""
    if not row.get("fired"):
        return None
    if row.get("crashed"):
        return False
    if row.get("launched") and not row.get("recovered"):
        return False
    return row.get("in_range") is not False


def run_batch(study: Study, cfg: VehicleConfig, point: int, first: int, count: int) -> dict[str, Any]:
    """Runs ``first`` .. ``first + count - 1`` of ``point`` and their rows."""
    rows = [run_one(study, cfg, point, r) for r in range(first, first + count)]
    return {"point": point, "first": first, "rows": rows}
