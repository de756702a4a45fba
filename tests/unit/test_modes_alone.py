"""Flight modes and the mission executor on a hand-built FlightContext: no autopilot, no simulation."""

from __future__ import annotations

import math

import pytest

from sitl.autopilot.autopilot import ALL_PARAMS
from sitl.autopilot.context import FlightContext, PilotInput
from sitl.autopilot.control.position import POS, RATE, VEL, NavLimits
from sitl.autopilot.events import (
    MissionCurrent,
    MissionFinished,
    MissionReached,
    StatusText,
)
from sitl.autopilot.mission.executor import MissionExecutor
from sitl.autopilot.mission.items import Cmd, MissionItem
from sitl.autopilot.modes import ARMABLE, LAUNCH_MODES, MODE_CLASSES, ModeId
from sitl.autopilot.modes.brake import Brake
from sitl.autopilot.modes.guided import Guided
from sitl.autopilot.modes.land import Land
from sitl.autopilot.modes.loiter import Loiter
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.core.params import ParamStore

LIMITS = NavLimits(5.0, 2.5, 1.5, 2.5, 1.0)


def _ctx(pos=(0.0, 0.0, -50.0), vel=(0.0, 0.0, 0.0), landed=False, mission=None) -> FlightContext:
    c = FlightContext(ParamStore(ALL_PARAMS), LocalFrame(GeoPoint(54.648056, 24.061944, 46.0)),
                      mission or MissionExecutor(), LIMITS, math.radians(30.0))
    c.pos_ned_m, c.vel_ned_mps, c.landed = pos, vel, landed
    return c


def test_the_registry_names_each_mode_by_its_arducopter_number():
    assert {int(m) for m in MODE_CLASSES} == {0, 2, 3, 4, 5, 6, 9, 16, 17}
    assert ARMABLE == {ModeId.STABILIZE, ModeId.ALT_HOLD, ModeId.GUIDED, ModeId.LOITER, ModeId.POSHOLD,
                       ModeId.BRAKE}
    assert ModeId.STABILIZE not in LAUNCH_MODES and ModeId.RTL not in LAUNCH_MODES
    assert ModeId.AUTO in LAUNCH_MODES and ModeId.AUTO not in ARMABLE


def test_loiter_holds_its_stopping_point_and_sticks_move_it():
    c = _ctx(vel=(2.0, 0.0, 0.0))
    mode = Loiter()
    mode.enter(c)
    # It stops where braking at 2.5 m/s² from 2 m/s ends: 0.8 m ahead.
    t = mode.update(c, 0.0025)
    assert (t.horizontal, t.vertical) == (POS, POS) and t.pos_ned_m[0] == pytest.approx(0.8)
    c.pilot = PilotInput(pitch=-1.0)  # full forward stick
    t = mode.update(c, 0.0025)
    assert t.vel_ned_mps[0] == pytest.approx(12.5) and t.vel_ned_mps[1] == pytest.approx(0.0, abs=1e-12)


def test_the_yaw_stick_turns_the_heading_target_by_pilot_y_rate():
    c = _ctx()
    c.pilot = PilotInput(yaw=1.0)
    t = Loiter().update(c, 0.5)
    rate = math.radians(202.5)   # PILOT_Y_RATE's default, ArduCopter's
    assert t.yaw_rad == pytest.approx(0.5 * rate) and t.yaw_rate_radps == pytest.approx(rate)


def test_guided_flies_a_straight_line_and_a_velocity_times_out():
    c = _ctx()
    g = Guided()
    g.enter(c)
    g.goto(c, (30.0, 40.0, -50.0))
    t = g.update(c, 0.1)
    assert t.horizontal == POS and math.atan2(t.vel_ned_mps[1], t.vel_ned_mps[0]) == pytest.approx(math.atan2(40, 30))
    g.set_velocity(c, (1.0, 0.0, 0.0))
    assert g.update(c, 0.01).horizontal == VEL
    c.now_us += 3_100_000
    assert g.update(c, 0.01).horizontal == POS  # 3 s without a new setpoint: stop and hold


def test_brake_stops_then_holds():
    c = _ctx(vel=(3.0, 0.0, 0.0))
    b = Brake()
    b.enter(c)
    assert b.update(c, 0.01).horizontal == VEL
    c.vel_ned_mps = (0.1, 0.0, 0.0)
    t = b.update(c, 0.01)
    assert t.horizontal == POS and t.pos_ned_m == c.pos_ned_m


def test_land_descends_and_asks_for_the_disarm_on_touchdown():
    c = _ctx(pos=(0.0, 0.0, -20.0))
    land = Land()
    land.enter(c)
    t = land.update(c, 0.01)
    assert t.vertical == RATE and 0.5 < t.vel_ned_mps[2] <= 1.5  # blending down from WPNAV_SPEED_DN
    c.landed = True
    land.update(c, 0.01)
    req = c.take_requests()
    assert req.disarm_reason == "Landed: disarming"
    assert any(isinstance(e, StatusText) and e.text == "Landing" for e in req.events)


def test_the_executor_flies_a_mission_through_the_context_alone():
    mis = MissionExecutor()
    home = MissionItem(0, 0, Cmd.NAV_WAYPOINT, x=54.648056, y=24.061944, z=46.0)
    wp = MissionItem(1, 1, Cmd.NAV_WAYPOINT, x=2.0, y=0.0, z=-50.0)  # LOCAL_NED, 2 m north
    mis.load([home, wp, MissionItem(2, 2, Cmd.DO_CHANGE_SPEED, param2=3.0)])
    c = _ctx(mission=mis)
    assert mis.ready() and mis.first_index() == 1
    for _ in range(2000):
        c.now_us += 2500
        t = mis.update(c, 0.0025)
        c.pos_ned_m = t.pos_ned_m  # a perfect vehicle: it is where the carrot is
        if mis.finished:
            break
    events = c.take_requests().events
    assert [e.seq for e in events if isinstance(e, MissionReached)] == [1, 2]
    assert [e.seq for e in events if isinstance(e, MissionCurrent)] == [1, 2]
    assert any(isinstance(e, MissionFinished) for e in events) and c.nav_speed_mps == 3.0
