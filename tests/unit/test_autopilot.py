"""The autopilot through the Simulation API, socket-free and faster than real time."""

from __future__ import annotations

import math

import pytest

from sitl.autopilot.autopilot import ALL_PARAMS
from sitl.autopilot.events import MissionFinished, MissionReached, StatusText
from sitl.autopilot.mission.items import MissionItem
from sitl.autopilot.modes import ModeId
from sitl.autopilot.outcome import Result
from sitl.core.params import ParamDef, ParamStore
from sitl.errors import ParamError
from sitl.runtime.simulation import Simulation


def _texts(events):
    return [e.text for e in events if isinstance(e, StatusText)]


def _tilt_deg(sim):
    r, p, _ = sim.state.euler_rad()
    return math.degrees(math.acos(math.cos(r) * math.cos(p)))


@pytest.fixture
def hover(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50")
    sim.run_for(0.5)
    return sim


def test_takeoff_to_50m_overshoot_and_hover(default_vehicle):
    sim = Simulation(default_vehicle)
    assert sim.commands.set_mode(ModeId.GUIDED).ok and sim.commands.arm().ok and sim.commands.takeoff(50.0).ok
    peak = 0.0
    assert sim.run_until(lambda s: s.state.altitude_m > 49.0, 60.0)
    for _ in range(150):  # 15 s after reaching 49 m: the overshoot, if any, is over
        sim.run_for(0.1)
        peak = max(peak, sim.state.altitude_m)
    assert peak <= 50.0 * 1.05
    for _ in range(100):  # then 10 s of hover
        sim.run_for(0.1)
        assert abs(sim.state.altitude_m - 50.0) < 0.1
        assert math.hypot(*sim.state.pos_ned_m[:2]) < 0.1
        assert _tilt_deg(sim) < 1.0


def _square_mission(ap, side_m=40.0, alt_m=50.0, repeat=0):
    def item(seq, cmd, n=None, e=None, z=0.0, p1=0.0, p2=0.0):
        if n is None:
            return MissionItem(seq, 3, cmd, p1, p2, z=z)
        g = ap.local.ned_to_geodetic((n, e, 0.0))
        return MissionItem(seq, 3, cmd, p1, p2, x=g.lat_deg, y=g.lon_deg, z=z)
    h = side_m / 2
    home = ap.local.home
    items = [MissionItem(0, 0, 16, x=home.lat_deg, y=home.lon_deg, z=home.alt_m),  # home slot
             item(1, 22, z=alt_m)]
    for i, (n, e) in enumerate([(h, h), (h, -h), (-h, -h), (-h, h)]):
        items.append(item(2 + i, 16, n, e, alt_m))
    seq = len(items)
    if repeat:
        items.append(MissionItem(seq, 2, 177, 2, repeat))
        seq += 1
    items.append(MissionItem(seq, 2, 20))
    return items


def _fly_mission(sim, items, timeout_s=600.0):
    ap = sim.autopilot
    sim.commands.load_mission(items)
    assert sim.commands.set_mode(ModeId.GUIDED).ok and sim.commands.arm().ok
    assert sim.commands.start_mission().ok and ap.mode_id is ModeId.AUTO
    events = []
    done = sim.run_until(lambda s: (events.extend(s.drain_events()) or not s.autopilot.armed), timeout_s)
    events.extend(sim.drain_events())
    return done, events


def test_square_mission_completes_and_lands_at_home(default_vehicle):
    sim = Simulation(default_vehicle)
    done, events = _fly_mission(sim, _square_mission(sim.autopilot))
    assert done and sim.state.landed
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 1.0
    reached = [e.seq for e in events if isinstance(e, MissionReached)]
    assert reached == [1, 2, 3, 4, 5, 6]
    assert any(isinstance(e, MissionFinished) for e in events)
    assert "Landed: disarming" in _texts(events)


def test_do_jump_loops_the_stated_number_of_times(default_vehicle):
    sim = Simulation(default_vehicle)
    sim.autopilot.params.set("WPNAV_SPEED", 1000)
    done, events = _fly_mission(sim, _square_mission(sim.autopilot, repeat=2))
    assert done
    reached = [e.seq for e in events if isinstance(e, MissionReached)]
    # The square's corners (2..5) once, then twice more by the jump.
    assert [reached.count(s) for s in (2, 3, 4, 5)] == [3, 3, 3, 3]
    assert reached.count(6) == 1 and reached[-1] == 7


def test_momentum_launch_at_60_recovers(hover):
    out = hover.launch(60.0)
    assert out.accepted
    assert hover.run_until(lambda s: s.launch_monitor.report.complete, 30.0)
    r = out.report
    assert r.ground_contact_s is None
    # Tilt bound: the pitch kick (2.5 rad/s) must stay well inside ANGLE_MAX (30°).
    assert r.max_tilt_deg < 20.0
    assert r.recovery_time_s is not None and r.recovery_time_s < 2.0
    hover.run_for(3.0)
    assert math.hypot(*hover.state.pos_ned_m[:2]) < 1.0
    assert abs(hover.state.altitude_m - 50.0) < 0.5
    assert hover.autopilot.model.mass_kg == pytest.approx(4.0)  # thrust compensation


def test_thesis_launch_reaches_the_ground_in_its_window(thesis_vehicle):
    sim = Simulation(thesis_vehicle, scenario="hover50")
    sim.run_for(0.5)
    out = sim.launch(60.0)
    assert sim.run_until(lambda s: s.launch_monitor.report.complete, 30.0)
    r = out.report
    assert r.ground_contact_s is not None and r.ground_contact_s < r.open_loop_s == 10.0
    assert r.recovery_time_s is None and r.crashed
    assert any("reached the ground" in n for n in r.notes)


def test_thesis_launch_with_short_window_recovers(thesis_vehicle):
    sim = Simulation(thesis_vehicle, scenario="hover50")
    sim.run_for(0.5)
    out = sim.launch(60.0, thesis_window_s=1.0)
    assert sim.run_until(lambda s: s.launch_monitor.report.complete, 60.0)
    assert out.report.ground_contact_s is None
    assert out.report.recovery_time_s is not None and out.report.recovery_time_s < 15.0


def test_mission_with_launch_item_launches_there_and_carries_on(default_vehicle):
    sim = Simulation(default_vehicle)
    ap = sim.autopilot
    items = _square_mission(ap)
    # Launch at 60 m/s after the second corner, then carry on.
    items = items[:4] + [MissionItem(4, 2, 31010, 60.0)] + [
        MissionItem(i.seq + 1, i.frame, i.command, i.param1, i.param2, i.param3, i.param4, i.x, i.y, i.z)
        for i in items[4:]]
    done, events = _fly_mission(sim, items)
    assert done and not sim.rocket_loaded
    reached = [e.seq for e in events if isinstance(e, MissionReached)]
    assert reached == [1, 2, 3, 4, 5, 6, 7]
    report = sim.launch_monitor.report
    corner = ap.local.geodetic_to_ned(type(ap.local.home)(items[3].x, items[3].y, 0.0))
    assert math.hypot(report.launch_pos_ned_m[0] - corner[0], report.launch_pos_ned_m[1] - corner[1]) < 2.5
    assert report.recovery_time_s is not None
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 1.0


def test_launch_interlocks_refuse_with_reasons(default_vehicle):
    ground = Simulation(default_vehicle)
    out = ground.launch(60.0)
    assert out.refusal.code == "disarmed" and ground.rocket_loaded
    ground.commands.set_mode(ModeId.GUIDED)
    ground.commands.arm()
    out = ground.launch(60.0)
    assert out.refusal.code == "on_ground" and "ground" in out.refusal.reason
    ground.commands.takeoff(5.0)
    ground.run_until(lambda s: abs(s.state.altitude_m - 5.0) < 0.1, 30.0)
    before = ground.state
    out = ground.launch(60.0)
    assert out.refusal.code == "below_min_alt" and "LNCH_MIN_ALT" in out.refusal.reason
    assert ground.state == before and ground.rocket_loaded
    assert any("Launch refused" in t for t in _texts(ground.drain_events()))


def test_launch_refused_without_rocket_and_in_rtl(hover):
    assert hover.launch(60.0).accepted
    hover.run_until(lambda s: s.launch_monitor.report.complete, 30.0)
    assert hover.launch(60.0).refusal.code == "no_rocket"
    hover.reset()
    assert hover.rocket_loaded and hover.commands.set_mode(ModeId.RTL).ok
    out = hover.launch(60.0)
    assert out.refusal.code == "mode" and "RTL" in out.refusal.reason


def test_gcs_loss_triggers_rtl(hover):
    ap = hover.autopilot
    ap.params.set("FS_GCS_ENABLE", 1)   # the default vehicle file's (ArduCopter's default is off)
    hover.commands.on_gcs_heartbeat(hover.t_us)
    hover.run_for(3.0)
    hover.commands.check_gcs(hover.t_us)
    assert ap.mode_id is ModeId.GUIDED
    hover.run_for(3.0)
    hover.commands.check_gcs(hover.t_us)
    assert ap.mode_id is ModeId.RTL and ap.gcs_failsafe
    assert any("GCS lost" in t for t in _texts(hover.drain_events()))


def test_no_gcs_ever_seen_means_no_failsafe(hover):
    hover.run_for(10.0)
    hover.commands.check_gcs(hover.t_us)
    assert hover.autopilot.mode_id is ModeId.GUIDED


def test_low_battery_triggers_rtl(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50", param_overrides={"BATT_LOW_MAH": 9990, "BATT_FS_LOW_ACT": 2})
    assert sim.run_until(lambda s: s.autopilot.mode_id is ModeId.RTL, 30.0)
    texts = _texts(sim.drain_events())
    assert any("Battery low" in t and "RTL" in t for t in texts)
    assert sim.battery.consumed_mah > 10.0 and sim.battery.voltage_v < 25.2


def test_battery_sags_under_load(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50")
    sim.run_for(2.0)
    b = sim.battery
    # Hover at 5 kg: ~520 W of rotor power, 0.75 efficient → ~30 A from a 25 V pack.
    assert 20.0 < b.current_a < 40.0
    assert b.voltage_v < 25.2 - 0.2  # sag through 15 mΩ plus the curve


@pytest.mark.parametrize("mode", [ModeId.LOITER, ModeId.POSHOLD, ModeId.BRAKE, ModeId.ALT_HOLD])
def test_holding_modes_hold_with_neutral_sticks(hover, mode):
    assert hover.commands.set_mode(mode).ok
    hover.run_for(5.0)
    assert abs(hover.state.altitude_m - 50.0) < 0.2
    if mode is not ModeId.ALT_HOLD:
        assert math.hypot(*hover.state.pos_ned_m[:2]) < 0.2


def test_stabilize_with_neutral_sticks_stays_level(hover):
    assert hover.commands.set_mode(ModeId.STABILIZE).ok
    hover.run_for(3.0)
    assert _tilt_deg(hover) < 1.0 and abs(hover.state.vel_ned_mps[2]) < 1.0


def test_land_mode_lands_and_disarms(hover):
    assert hover.commands.set_mode(ModeId.LAND).ok
    assert hover.run_until(lambda s: not s.autopilot.armed, 200.0)
    assert hover.state.landed and hover.last_touchdown.speed_mps < 1.0


def test_arming_checks(default_vehicle):
    sim = Simulation(default_vehicle)
    ap = sim.autopilot
    for mode in (ModeId.AUTO, ModeId.RTL, ModeId.LAND):
        ap.mode = ap.modes[mode]
        out = sim.commands.arm()
        assert out.result is Result.FAILED and "not armable" in out.reason
    sim.commands.set_mode(ModeId.GUIDED)
    assert sim.commands.arm().ok and sim.commands.arm().ok  # idempotent
    sim.run_for(11.0)  # DISARM_DELAY: armed, landed and idle for 10 s
    assert not ap.armed
    assert any("Auto disarmed" in t for t in _texts(sim.drain_events()))


def test_disarm_in_flight_needs_force(hover):
    ap = hover.autopilot
    assert hover.commands.disarm().result is Result.FAILED and ap.armed   # ArduCopter's answer, measured
    assert hover.commands.disarm(force=True).ok and not ap.armed


def test_guided_goto_flies_a_straight_line(hover):
    assert hover.commands.goto((30.0, 40.0, -60.0)).ok
    worst = 0.0
    for _ in range(300):
        hover.run_for(0.1)
        n, e, _ = hover.state.pos_ned_m
        worst = max(worst, abs(n * 0.8 - e * 0.6))  # distance from the line through (30, 40)
    assert hover.autopilot.distance_to((30.0, 40.0, -60.0)) < 0.2
    assert worst < 0.5


def test_params_are_typed_ranged_and_documented():
    store = ParamStore(ALL_PARAMS)
    assert all(len(n) <= 16 for n in store.names)
    assert store.get("ANGLE_MAX") == 3000 and store.get("LNCH_MIN_ALT") == 10.0
    with pytest.raises(ParamError, match="outside"):
        store.set("ANGLE_MAX", 99999)
    with pytest.raises(ParamError, match="not finite"):
        store.set("WPNAV_SPEED", float("nan"))
    with pytest.raises(ParamError, match="unknown"):
        store.set("NO_SUCH_PARAM", 1)
    with pytest.raises(ParamError, match="whole number"):
        store.set("FS_GCS_ENABLE", 1.5)
    assert store.get("ANGLE_MAX") == 3000  # unchanged by the refused writes
    with pytest.raises(ValueError):
        ParamDef("A_VERY_LONG_PARAMETER", 0, 0, 1, "", "too long")


def test_vehicle_param_overrides_apply_and_bad_ones_fail(default_vehicle):
    sim = Simulation(default_vehicle, param_overrides={"WPNAV_SPEED": 800})
    assert sim.autopilot.params.get("WPNAV_SPEED") == 800
    with pytest.raises(ParamError, match="NOPE"):
        Simulation(default_vehicle, param_overrides={"NOPE": 1})


def test_rtl_climbs_to_rtl_alt_before_returning(default_vehicle):
    sim = Simulation(default_vehicle)
    sim.commands.set_mode(ModeId.GUIDED)
    sim.commands.arm()
    sim.commands.takeoff(5.0)
    sim.run_until(lambda s: abs(s.state.altitude_m - 5.0) < 0.2, 30.0)
    sim.commands.goto((30.0, 0.0, -5.0))
    sim.run_until(lambda s: s.autopilot.distance_to((30.0, 0.0, -5.0)) < 0.3, 60.0)
    assert sim.commands.set_mode(ModeId.RTL).ok
    # It climbs to RTL_ALT (15 m) over the spot before heading home.
    sim.run_until(lambda s: s.state.altitude_m > 14.5, 30.0)
    assert sim.state.pos_ned_m[0] > 29.0
    assert sim.run_until(lambda s: not s.autopilot.armed, 200.0)
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 1.0


def test_a_mission_without_a_home_slot_flies_its_first_item(default_vehicle):
    """MAVSDK's Mission plugin: seq 0 is a real item (frame 3), not home."""
    sim = Simulation(default_vehicle)
    ap = sim.autopilot
    g = ap.local.ned_to_geodetic((15.0, 0.0, 0.0))
    items = [MissionItem(0, 3, 22, z=20.0), MissionItem(1, 3, 16, x=g.lat_deg, y=g.lon_deg, z=20.0),
             MissionItem(2, 2, 21)]
    done, events = _fly_mission(sim, items)
    reached = [e.seq for e in events if isinstance(e, MissionReached)]
    assert done and reached[:2] == [0, 1]
    assert sim.state.pos_ned_m[0] == pytest.approx(15.0, abs=2.5)  # WPNAV_RADIUS 2 m, then it stops
