"""Launch safety: the predicted impact, range safety before ignition, the launch faults (issue #24)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl.autopilot.events import StatusText
from sitl.autopilot.mission.items import MissionItem
from sitl.autopilot.modes import ModeId
from sitl.config import load_vehicle
from sitl.core.params import ParamError
from sitl.mavlink.dialect import MAV
from sitl.physics.impact_prediction import (
    ELLIPSE_SCALE,
    ImpactPrediction,
    LaunchError,
    LaunchUncertainty,
    aim,
    ballistic_lander,
    predict_impact,
)
from sitl.physics.rocket_ballistic import RocketState
from sitl.runtime.simulation import Simulation

CFG = load_vehicle("default")


def _hover(seed: int = 1, **params: float) -> Simulation:
    sim = Simulation(CFG.vehicle, scenario="hover50", seed=seed, param_overrides={**CFG.param_overrides, **params})
    sim.run_for(1.0)
    return sim


def _texts(sim: Simulation) -> list[str]:
    return [e.text for e in sim.drain_events() if isinstance(e, StatusText)]


def _circle_fence(sim: Simulation, radius_m: float, inclusion: bool = True, centre=(54.648056, 24.061944)) -> None:
    cmd = MAV.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION if inclusion else MAV.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
    item = MissionItem(seq=0, frame=MAV.MAV_FRAME_GLOBAL, command=cmd, param1=radius_m, x=centre[0], y=centre[1],
                       z=0.0)
    sim.commands.load_fence([item])


# -- the prediction ---------------------------------------------------------------------------------

def test_ellipse_axes_outline_and_containment_follow_the_covariance():
    # A covariance whose principal axes are at 30 deg: sigma 4 m along 30 deg, 1 m across.
    th = math.radians(30.0)
    c, s = math.cos(th), math.sin(th)
    nn, ne, ee = 16 * c * c + s * s, (16 - 1) * c * s, 16 * s * s + c * c
    p = ImpactPrediction((100.0, 50.0), nn, ne, ee, 3.0)
    major, minor, bearing = p.axes_m()
    assert (major, minor, bearing) == pytest.approx((4 * ELLIPSE_SCALE, ELLIPSE_SCALE, 30.0))
    assert ELLIPSE_SCALE == pytest.approx(math.sqrt(5.991464547), rel=1e-9)   # chi2(2) at 95 %
    for n, e in p.outline(36):
        assert p.mahalanobis(n, e) == pytest.approx(ELLIPSE_SCALE, rel=1e-9)
    assert p.contains(100.0 + 9.0 * c, 50.0 + 9.0 * s) and not p.contains(100.0 - 3.0 * s, 50.0 + 3.0 * c)


def test_aim_turns_and_scales_the_velocity_relative_to_the_launcher():
    rocket = RocketState((0.0, 0.0, -50.0), (61.0, 2.0, 0.0))
    turned = aim(rocket, (1.0, 2.0, 0.0), LaunchError(1.1, math.radians(3.0), math.radians(-4.0)))
    rel = np.subtract(turned.vel_ned_mps, (1.0, 2.0, 0.0))
    assert np.linalg.norm(rel) == pytest.approx(66.0)
    assert math.degrees(math.atan2(-rel[2], math.hypot(rel[0], rel[1]))) == pytest.approx(3.0, abs=0.01)  # up
    assert math.degrees(math.atan2(rel[1], rel[0])) == pytest.approx(-4.0, abs=0.01)   # to the left
    assert aim(rocket, (1.0, 2.0, 0.0), LaunchError()) is rocket


def test_the_spread_grows_with_each_uncertainty_and_vanishes_without():
    rocket = RocketState((0.0, 0.0, -50.0), (60.0, 0.0, 0.0))
    air = ballistic_lander(1.0, 0.00098, 1.225, 9.80665)
    none = predict_impact(rocket, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), LaunchUncertainty(0.0, 0.0, 0.0), air)
    vacuum_m = 60.0 * math.sqrt(100 / 9.80665)      # 50 m of fall at 60 m/s, no air
    no_air = predict_impact(rocket, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), LaunchUncertainty(0.0, 0.0, 0.0),
                            ballistic_lander(1.0, 0.0, 1.225, 9.80665))
    assert no_air.impact_ne_m[0] == pytest.approx(vacuum_m, abs=0.01) and no_air.impact_ne_m[1] == 0.0
    assert none.axes_m()[0] == 0.0 and 0.95 * vacuum_m < none.impact_ne_m[0] < vacuum_m   # drag: 4 % shorter
    speed = predict_impact(rocket, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), LaunchUncertainty(0.0, 0.02, 0.0), air)
    # 2 % of the speed is 2 % of the range (drag aside), along the line of fire
    assert math.sqrt(speed.cov_nn_m2) == pytest.approx(0.02 * none.impact_ne_m[0], rel=0.05) and speed.cov_ee_m2 == 0
    pointing = predict_impact(rocket, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), LaunchUncertainty(0.0, 0.0, 0.01), air)
    assert math.sqrt(pointing.cov_ee_m2) == pytest.approx(0.01 * none.impact_ne_m[0], rel=0.05)


def test_the_prediction_is_where_a_clean_launch_lands_and_turns_with_the_heading():
    sim = _hover()
    p = sim.predict_impact()
    out = sim.launch(60.0)
    assert out.accepted and out.fault == ""
    sim.run_until(lambda s: s.launch_monitor.report.complete, 60.0)
    r = sim.launch_monitor.report
    assert math.dist(r.rocket_impact_ned_m[:2], p.impact_ne_m) < 0.1 and r.impact_sigma < 0.1
    assert r.predicted_impact_ne_m == p.impact_ne_m
    # Facing east, the rocket lands east of the vehicle, as far.
    east = _hover()
    assert east.commands.set_mode(ModeId.GUIDED).ok and east.commands.condition_yaw(90.0, 0.0, 1, False).ok
    east.run_for(8.0)
    q = east.predict_impact()
    assert q.impact_ne_m[1] == pytest.approx(p.impact_ne_m[0], abs=2.0) and abs(q.impact_ne_m[0]) < 2.0


def test_a_wind_moves_the_prediction_downwind():
    calm = _hover().predict_impact()
    windy = _hover(SIM_WIND_SPD=10.0, SIM_WIND_DIR=270.0)     # from the west
    windy.run_for(5.0)
    assert windy.predict_impact().impact_ne_m[1] - calm.impact_ne_m[1] > 1.0


def test_a_hundred_seeded_launches_land_inside_their_ellipse_at_least_ninety_times():
    """The figure the README reports: launches whose speed and pointing scatter as the launcher's
    tolerances say (SIM_LNCH_VSD 2 %, SIM_LNCH_PNT 1 deg, what LNCH_PRED_* assume) in a random wind."""
    rng = np.random.default_rng(7)
    inside = 0
    for seed in range(100):
        sim = _hover(seed, SIM_LNCH_VSD=2.0, SIM_LNCH_PNT=1.0, SIM_WIND_SPD=float(rng.uniform(0, 8)),
                     SIM_WIND_DIR=float(rng.uniform(0, 360)))
        sim.fly_rocket_in_step = False
        out = sim.launch(60.0)
        landed = sim.finish_rocket()
        prediction = sim.launch_monitor.prediction
        assert out.accepted and landed is not None and not landed.in_flight
        inside += prediction.contains(landed.pos_ned_m[0], landed.pos_ned_m[1])
    assert 90 <= inside < 100   # 93 here; all 100 would say the ellipse is too wide


# -- range safety ------------------------------------------------------------------------------------

def test_a_launch_whose_ellipse_leaves_the_fence_is_refused_with_the_distance_and_nothing_fires():
    sim = _hover(LNCH_RANGE_CHK=1)
    _circle_fence(sim, 120.0)
    major = sim.predict_impact().axes_m()[0]
    out = sim.launch(60.0)
    assert not out.accepted and out.refusal.code == "range_fence" and not out.refusal.temporary
    over = int(out.reason.split(" by ")[1].split()[0])
    assert over == pytest.approx(sim.predict_impact().impact_ne_m[0] + major - 120.0, abs=2.0)
    assert any(t.startswith("Launch: impact ellipse leaves the fence by") for t in _texts(sim))
    assert sim.rocket_loaded and sim.launch_monitor is None and sim.rocket is None
    # The servo trigger is refused the same way; with the check off the launch goes.
    assert not sim.fire_launcher("its output").accepted and sim.rocket_loaded
    sim.params.set("LNCH_RANGE_CHK", 0)
    assert sim.launch(60.0).accepted


def test_a_wide_fence_lets_it_go_and_an_exclusion_zone_or_the_wind_stops_it():
    sim = _hover(LNCH_RANGE_CHK=1)
    _circle_fence(sim, 300.0)
    assert sim.launch(60.0).accepted
    zone = _hover(LNCH_RANGE_CHK=1)
    # an exclusion circle 10 m across around the predicted impact point
    n, _ = zone.predict_impact().impact_ne_m
    lat = 54.648056 + math.degrees(n / 6_378_137.0)
    _circle_fence(zone, 10.0, inclusion=False, centre=(lat, 24.061944))
    out = zone.launch(60.0)
    assert not out.accepted and "is in an exclusion zone" in out.reason
    windy = _hover(LNCH_RANGE_CHK=1, LNCH_WIND_MAX=5.0, SIM_WIND_SPD=8.0)
    out = windy.launch(60.0)
    assert not out.accepted and out.refusal.code == "range_wind" and "LNCH_WIND_MAX 5" in out.reason


def test_a_refused_mission_launch_takes_lnch_fail_act():
    sim = _hover(LNCH_RANGE_CHK=1, LNCH_FAIL_ACT=2)
    _circle_fence(sim, 100.0)
    home = sim.autopilot.local.home
    sim.commands.load_mission([MissionItem(0, 0, 16, x=home.lat_deg, y=home.lon_deg),   # the home slot
                               MissionItem(1, 2, 31010, 60.0),                          # launch at 60 m/s
                               MissionItem(2, 3, 16, x=home.lat_deg + 1e-4, y=home.lon_deg, z=50.0)])
    assert sim.commands.start_mission().ok and sim.autopilot.mode_id is ModeId.AUTO
    sim.run_for(0.5)
    assert sim.autopilot.mode_id is ModeId.RTL and sim.rocket_loaded
    texts = _texts(sim)
    assert any(t.startswith("Launch: impact ellipse leaves the fence") for t in texts)
    assert any("Launch failed: mission launch item 1 refused" in t and t.endswith("RTL") for t in texts)


# -- the faults --------------------------------------------------------------------------------------

def test_a_misfire_is_reported_and_after_lnch_timeout_the_autopilot_holds():
    sim = _hover(SIM_LNCH_MISF=1.0, LNCH_FAIL_ACT=1, LNCH_TIMEOUT=1.5)
    out = sim.launch(60.0)
    assert out.accepted and out.fault == "misfire" and out.report is None
    assert any("did not leave" in t for t in _texts(sim))
    sim.run_for(1.4)
    assert sim.autopilot.mode_id is ModeId.GUIDED and not sim.launch(60.0).accepted   # still waiting: busy
    sim.run_for(0.2)
    assert sim.autopilot.mode_id is ModeId.LOITER and sim.rocket_loaded
    assert any("Launch failed: the rocket did not leave 1.5 s after ignition; LOITER" in t for t in _texts(sim))


def test_a_hang_fire_after_the_timeout_still_fires_during_the_fail_action():
    sim = _hover(seed=2, SIM_LNCH_HANG=1.0, SIM_LNCH_HANG_S=20.0, LNCH_FAIL_ACT=2, LNCH_TIMEOUT=1.0)
    delay = sim.faults.draw().delay_s   # the draw this seed's launch will make
    sim.faults.reseed(sim.seed)
    assert delay > 1.5
    assert sim.launch(60.0).accepted and sim.rocket_loaded
    sim.run_for(delay - 0.1)
    assert sim.autopilot.mode_id is ModeId.RTL and sim.rocket_loaded
    sim.run_for(0.2)
    assert not sim.rocket_loaded and sim.launch_monitor.report.fault == f"hang-fire {delay:.2f} s"
    assert any("late ignition" in t for t in _texts(sim))


def test_a_cato_bursts_the_motor_the_airframe_takes_the_impulse_and_nothing_flies():
    clean = _hover()
    clean.launch(60.0)
    sim = _hover(SIM_LNCH_CATO=1.0, SIM_LNCH_CATO_I=10.0)
    m_before = sim.model.mass.mass_kg
    out = sim.launch(60.0)
    assert out.accepted and out.fault == "cato" and sim.rocket is None and not sim.rocket_loaded
    assert sim.model.mass.mass_kg == pytest.approx(m_before - CFG.vehicle.rocket.mass_kg)
    dv = math.hypot(*out.report.recoil_velocity_ned_mps[:2])
    assert dv == pytest.approx(10.0 / CFG.vehicle.quad_mass_kg, rel=0.02)   # J / m_q, backwards
    assert out.report.recoil_velocity_ned_mps[0] < 0 and out.report.rocket_impact_ned_m is None
    sim.run_until(lambda s: s.launch_monitor.report.complete, 30.0)
    assert sim.launch_monitor.report.recovery_time_s is not None


def test_a_crooked_launch_leaves_by_the_drawn_error_and_the_draws_repeat_with_the_seed():
    faulty = dict(SIM_LNCH_PNT=3.0, SIM_LNCH_VSD=5.0)
    a, b, clean = _hover(seed=5, **faulty), _hover(seed=5, **faulty), _hover(seed=5)
    draw = a.faults.draw()
    assert b.faults.draw() == draw and draw.kind == "ok"
    # Another fault's probability changes nothing of these draws.
    assert _hover(seed=5, SIM_LNCH_HANG=0.0001, **faulty).faults.draw().error == draw.error
    a.faults.reseed(a.seed)
    out = a.launch(60.0)
    assert out.fault == draw.describe() and "pointing" in out.fault and "speed" in out.fault
    clean.launch(60.0)
    v0 = (0.0, 0.0, 0.0)   # hovering: the launcher is (all but) still
    rel_a, rel_c = np.subtract(a.rocket.vel_ned_mps, v0), np.subtract(clean.rocket.vel_ned_mps, v0)
    angle = math.degrees(math.acos(np.dot(rel_a, rel_c) / np.linalg.norm(rel_a) / np.linalg.norm(rel_c)))
    assert angle == pytest.approx(math.degrees(math.hypot(draw.error.pitch_rad, draw.error.yaw_rad)), abs=0.05)
    assert np.linalg.norm(rel_a) / np.linalg.norm(rel_c) == pytest.approx(draw.error.speed_factor, abs=1e-3)


def test_bad_values_for_the_new_parameters_are_refused_with_their_range():
    sim = _hover()
    for name, bad in (("LNCH_RANGE_CHK", 2), ("LNCH_WIND_MAX", -1.0), ("LNCH_PRED_WSD", 50.0),
                      ("LNCH_PRED_VSD", -2.0), ("LNCH_PRED_PSD", 90.0), ("LNCH_TIMEOUT", 0.0),
                      ("LNCH_FAIL_ACT", 7), ("SIM_LNCH_MISF", 1.5), ("SIM_LNCH_HANG", -0.1),
                      ("SIM_LNCH_HANG_S", 0.0), ("SIM_LNCH_CATO", 2.0), ("SIM_LNCH_CATO_I", -5.0),
                      ("SIM_LNCH_VSD", 80.0), ("SIM_LNCH_PNT", 45.0), ("SIM_LNCH_STUCK", 1.1),
                      ("SIM_LNCH_STUCK_S", -1.0), ("SIM_LNCH_SHORT", -0.5), ("SIM_LNCH_SHORT_F", 1.5),
                      ("SIM_LNCH_MISAL", 25.0)):
        before = sim.params.get(name)
        with pytest.raises(ParamError, match="outside"):
            sim.params.set(name, bad)
        assert sim.params.get(name) == before


# -- a motor-driven rocket's faults (the J360 vehicle) -----------------------------------------------

J360 = load_vehicle("j360")


def _j360(seed: int = 2, **params: float) -> Simulation:
    sim = Simulation(J360.vehicle, scenario="hover50", seed=seed, param_overrides={**J360.param_overrides, **params})
    sim.run_for(1.0)
    return sim


def test_a_rocket_stuck_in_the_tube_pushes_the_vehicle_is_detected_and_then_comes_free():
    sim = _j360(SIM_LNCH_STUCK=1.0, SIM_LNCH_STUCK_S=0.3, LNCH_FAIL_ACT=1)
    mass = sim.model.mass.mass_kg
    out = sim.launch(0.0)
    assert out.accepted and out.fault == "stuck in the tube 0.30 s" and out.report is None
    sim.run_for(0.05)
    # The mass has not dropped, the thrust has pushed the vehicle along the tube (north and up)...
    assert sim.rocket_loaded and sim.model.mass.mass_kg == mass
    assert sim.state.vel_ned_mps[0] > 1.0
    # ... and the autopilot felt it without waiting for LNCH_TIMEOUT, and held.
    texts = _texts(sim)
    assert "Launch: thrust felt but the rocket did not leave (stuck in the tube)" in texts
    assert sim.autopilot.mode_id is ModeId.LOITER
    sim.run_for(0.3)
    assert not sim.rocket_loaded and sim.launch_monitor is not None
    assert any("came free" in t for t in _texts(sim))
    sim.run_until(lambda s: s.launch_monitor.report.complete, 60.0)
    assert sim.launch_monitor.report.rocket_impact_ned_m is not None


def test_a_rocket_stuck_for_good_keeps_its_mass_and_the_whole_burn_pushes():
    sim = _j360(SIM_LNCH_STUCK=1.0, SIM_LNCH_STUCK_S=0.0)
    assert sim.launch(0.0).fault == "stuck in the tube"
    sim.run_for(J360.vehicle.rocket.motor.burn_time_s + 0.5)
    assert sim.rocket_loaded and sim.launch_monitor is None and not sim.ignition_pending
    # about 1 kN.s along a 30 deg tube on a 5 kg vehicle: no autopilot saves that
    assert sim.run_until(lambda s: s.crashed, 15.0) and sim.rocket_loaded


def test_a_short_burn_and_a_misaligned_thrust_land_the_rocket_elsewhere_and_are_reported():
    ranges = {}
    for name, params in (("clean", {}), ("short", {"SIM_LNCH_SHORT": 1.0, "SIM_LNCH_SHORT_F": 0.5}),
                         ("askew", {"SIM_LNCH_MISAL": 1.0})):
        sim = _j360(**params)
        sim.fly_rocket_in_step = False
        out = sim.launch(0.0)
        sim.run_for(1.0)
        ranges[name] = (math.hypot(*sim.finish_rocket(0.02, 600.0).pos_ned_m[:2]), out.fault)
    assert ranges["clean"][1] == "" and ranges["short"][1] == "burnt short at 50 %"
    assert ranges["askew"][1] == "thrust 1.0 deg off its axis"
    assert ranges["short"][0] < 0.8 * ranges["clean"][0]   # half the impulse: a far shorter flight
    assert abs(ranges["askew"][0] - ranges["clean"][0]) > 10.0


def test_motor_cut_and_rest_keep_the_impulse_and_the_mass():
    m = J360.vehicle.rocket.motor
    cut, rest = m.cut_at(0.5), m.after(0.5)
    assert cut.total_impulse_ns == pytest.approx(m.impulse(0.5), abs=1e-3) and cut.mass(10.0) == pytest.approx(m.mass(0.5))
    assert cut.thrust(0.49) == pytest.approx(m.thrust(0.49)) and cut.thrust(0.51) == 0.0
    assert rest.total_impulse_ns + m.impulse(0.5) == pytest.approx(m.total_impulse_ns, rel=1e-9)
    assert rest.mass(0.0) == pytest.approx(m.mass(0.5)) and rest.mass(9.0) == pytest.approx(m.mass(9.0))
    assert m.after(5.0).total_impulse_ns == 0.0 and m.cut_at(5.0) is m


def test_a_motor_driven_rocket_has_a_prediction_and_range_safety_checks_it():
    sim = _j360(seed=4)
    t0 = sim.t_us
    p = sim.predict_impact()
    assert p is not None and sim.t_us == t0 and 2500.0 < p.impact_ne_m[0] < 3500.0
    out = sim.launch(0.0)
    assert out.accepted
    sim.fly_rocket_in_step = False
    sim.run_for(0.5)
    landed = sim.finish_rocket(0.02, 600.0)
    assert sim.launch_monitor.prediction.mahalanobis(*landed.pos_ned_m[:2]) < 0.5
    fenced = _j360(seed=4, LNCH_RANGE_CHK=1)
    _circle_fence(fenced, 2000.0)
    out = fenced.launch(0.0)
    assert not out.accepted and out.refusal.code == "range_fence" and fenced.rocket_loaded
