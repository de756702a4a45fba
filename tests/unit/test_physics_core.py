"""Physics: equilibrium, free fall, rigid-body invariants, ground contact, divergence."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl.core.frames import body_to_ned, quat_from_euler
from sitl.physics.integrators import renormalize_quaternion, rk4_step
from sitl.physics.model import QuadModel, StepStatus, VehicleState, step
from sitl.physics.vehicle_params import AeroParams
from sitl.physics.rigid_body import BodyConstants, derivative
from sitl.runtime.simulation import Simulation, SimulationStatus

G = 9.81


@pytest.mark.parametrize("loaded", [True, False])
def test_hover_command_balances_weight_with_zero_torque(default_vehicle, loaded):
    model = QuadModel.create(default_vehicle, loaded)
    force, torque = model.rotors.wrench(model.hover_rotor_speeds())
    assert force[2] == pytest.approx(-model.mass.mass_kg * G, rel=1e-12)
    assert force[0] == force[1] == 0.0
    assert max(abs(t) for t in torque) < 1e-12
    # Held at the hover throttles the vehicle stays put (motors already at speed).
    s = VehicleState(pos_ned_m=(0.0, 0.0, -50.0), rotor_radps=model.hover_rotor_speeds())
    for _ in range(2000):
        s = step(s, model.hover_throttles(), 0.001, model).state
    assert s.pos_ned_m[2] == pytest.approx(-50.0, abs=1e-9)
    assert max(abs(v) for v in s.vel_ned_mps) < 1e-9


def test_rocket_moves_centre_of_mass_and_inertia(default_vehicle):
    loaded = default_vehicle.mass_properties(True)
    empty = default_vehicle.mass_properties(False)
    assert loaded.mass_kg == pytest.approx(5.0) and empty.mass_kg == pytest.approx(4.0)
    # The rocket hangs 5 cm below the quadcopter's CoM: the system CoM moves 1 cm down.
    assert loaded.com_frd_m == pytest.approx((0.0, 0.0, 0.01))
    # Parallel axis: quad 4 kg at 1 cm, rocket 1 kg at 4 cm, rod 1·0.6²/12 about y and z.
    iyy = 0.06 + 4 * 0.01**2 + 1 * 0.04**2 + 1 * 0.6**2 / 12
    assert loaded.inertia_kgm2[1][1] == pytest.approx(iyy)
    assert empty.inertia_kgm2 == ((0.06, 0, 0), (0, 0.06, 0), (0, 0, 0.06))


def test_free_fall_accelerates_at_g(frictionless_vehicle):
    model = QuadModel.create(frictionless_vehicle, True)
    s = VehicleState(pos_ned_m=(0.0, 0.0, -100.0), vel_ned_mps=(3.0, 0.0, 0.0))
    for _ in range(2000):
        s = step(s, (0, 0, 0, 0), 0.001, model).state
    t = 2.0
    assert s.vel_ned_mps[2] == pytest.approx(G * t, rel=1e-12)
    assert s.pos_ned_m[2] == pytest.approx(-100.0 + 0.5 * G * t * t, rel=1e-12)
    assert s.pos_ned_m[0] == pytest.approx(6.0, rel=1e-12)


def _torque_free(inertia, omega0, seconds, dt):
    body = BodyConstants.create(2.0, inertia, 0.0, AeroParams())
    zero = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    x = [0, 0, 0, 0, 0, 0, *quat_from_euler(0.2, -0.3, 1.0), *omega0]
    for _ in range(int(round(seconds / dt))):
        x = rk4_step(derivative, x, dt, zero, zero, zero, body)
        renormalize_quaternion(x)
    return body, x


def _world_angular_momentum(inertia, x):
    q, w = x[6:10], x[10:13]
    h_body = np.array(inertia) @ np.array(w)
    return np.array(body_to_ned(q, h_body))


def test_torque_free_tumble_conserves_angular_momentum_and_unit_quaternion():
    inertia = ((0.05, 0.0, 0.0), (0.0, 0.08, 0.0), (0.0, 0.0, 0.12))
    # Spin near the intermediate axis: the unstable, tumbling case.
    omega0 = (0.05, 3.0, 0.05)
    x0 = [0, 0, 0, 0, 0, 0, *quat_from_euler(0.2, -0.3, 1.0), *omega0]
    l0 = _world_angular_momentum(inertia, x0)
    e0 = 0.5 * np.dot(omega0, np.array(inertia) @ omega0)
    body, x = _torque_free(inertia, omega0, 10.0, 0.001)
    l1 = _world_angular_momentum(inertia, x)
    assert np.linalg.norm(l1 - l0) / np.linalg.norm(l0) < 1e-6
    e1 = 0.5 * np.dot(x[10:13], np.array(inertia) @ np.array(x[10:13]))
    assert e1 == pytest.approx(e0, rel=1e-6)
    assert math.sqrt(sum(v * v for v in x[6:10])) == pytest.approx(1.0, abs=1e-12)
    # It really tumbled: the spin left the intermediate axis.
    assert abs(x[10]) > 0.5 or abs(x[12]) > 0.5


def test_energy_constant_in_frictionless_ballistic_flight(frictionless_vehicle):
    sim = Simulation(frictionless_vehicle, autopilot=False, initial_state=VehicleState(
        pos_ned_m=(0.0, 0.0, -500.0), vel_ned_mps=(12.0, -4.0, -30.0),
        q_wxyz=quat_from_euler(0.3, 0.1, 0.0), omega_frd_radps=(1.0, -2.0, 0.5)))
    e0 = sim.energy()
    sim.run_for(5.0)
    e1 = sim.energy()
    assert e1.total_j == pytest.approx(e0.total_j, rel=1e-9)
    assert e1.rotational_j == pytest.approx(e0.rotational_j, rel=1e-6)
    assert e1.potential_j != pytest.approx(e0.potential_j, rel=1e-3)  # energy did move around


def test_motor_lag_reaches_63_percent_at_tau(default_vehicle):
    model = QuadModel.create(default_vehicle, True)
    tau = default_vehicle.rotor.time_constant_s
    s = VehicleState(landed=True)
    target = 0.4 * default_vehicle.rotor.max_speed_radps
    n = int(round(tau / 0.001))
    for _ in range(n):
        s = step(s, (0.4, 0.4, 0.4, 0.4), 0.001, model).state
    assert s.rotor_radps[0] / target == pytest.approx(1 - math.exp(-1), abs=1e-9)


def test_vehicle_rests_on_the_ground(default_vehicle):
    sim = Simulation(default_vehicle, autopilot=False)
    sim.set_throttle((0.5, 0.5, 0.5, 0.5))  # below hover (0.70): cannot lift
    sim.run_for(3.0)
    s = sim.state
    assert s.landed and s.pos_ned_m == (0.0, 0.0, 0.0) and s.vel_ned_mps == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("drop_m,crash", [(0.2, False), (1.0, True)])
def test_touchdown_speed_and_crash(default_vehicle, drop_m, crash):
    sim = Simulation(default_vehicle, autopilot=False, initial_state=VehicleState(pos_ned_m=(0.0, 0.0, -drop_m)))
    sim.run_for(1.0)
    td = sim.last_touchdown
    assert td is not None and sim.state.landed and sim.state.pos_ned_m[2] == 0.0
    assert td.speed_mps == pytest.approx(math.sqrt(2 * G * drop_m), rel=0.01)
    assert td.crashed is crash


def test_takes_off_when_thrust_exceeds_weight(default_vehicle):
    sim = Simulation(default_vehicle, autopilot=False)
    sim.set_throttle((0.8, 0.8, 0.8, 0.8))
    sim.run_for(2.0)
    assert not sim.state.landed and sim.state.altitude_m > 1.0


def test_non_finite_state_stops_the_run_with_a_status(default_vehicle):
    sim = Simulation(default_vehicle, autopilot=False, initial_state=VehicleState(
        pos_ned_m=(0.0, 0.0, -10.0), vel_ned_mps=(1e308, 1e308, 0.0)))
    assert sim.step(5) is False
    assert sim.status is SimulationStatus.DIVERGED
    assert "non-finite" in sim.status_reason
    assert sim.t_us == 0 and sim.state.vel_ned_mps[0] == 1e308  # last finite state kept
    assert sim.step() is False  # stays stopped


def test_nan_throttle_is_treated_as_zero(default_vehicle):
    model = QuadModel.create(default_vehicle, True)
    r = step(VehicleState(pos_ned_m=(0, 0, -10.0)), (float("nan"),) * 4, 0.001, model)
    assert r.status is StepStatus.OK and r.state.rotor_radps == (0.0, 0.0, 0.0, 0.0)


def test_quadratic_drag_gives_terminal_velocity_and_wind_carries_the_vehicle(default_vehicle):
    from dataclasses import replace

    from sitl.physics.vehicle_params import AeroParams
    c = 0.5  # N/(m/s)², on the body z axis
    v = replace(default_vehicle, aero=AeroParams(quadratic_drag_frd_n_per_mps2=(0.0, 0.0, c)))
    sim = Simulation(v, autopilot=False, initial_state=VehicleState(pos_ned_m=(0.0, 0.0, -2000.0)))
    sim.run_for(20.0)
    assert sim.state.vel_ned_mps[2] == pytest.approx(math.sqrt(5.0 * G / c), rel=1e-3)
    # Linear drag and a 5 m/s east wind: a level vehicle on hover thrust drifts to the wind's speed.
    w = replace(default_vehicle, aero=AeroParams(linear_drag_frd_n_per_mps=(2.0, 2.0, 2.0),
                                                 wind_ned_mps=(0.0, 5.0, 0.0)))
    m = QuadModel.create(w, True)
    sim = Simulation(w, autopilot=False, initial_state=VehicleState(pos_ned_m=(0.0, 0.0, -500.0),
                                                                    rotor_radps=m.hover_rotor_speeds()))
    sim.set_throttle(m.hover_throttles())
    sim.run_for(30.0)  # time constant m/c = 2.5 s
    assert sim.state.vel_ned_mps[1] == pytest.approx(5.0, rel=1e-3)
    assert abs(sim.state.vel_ned_mps[2]) < 1e-6


def test_clocks_map_simulated_time_to_the_wall_and_the_link():
    from sitl.runtime.clock import (
        AsFastAsPossibleClock,
        ManualClock,
        RealTimeClock,
        make_clock,
    )
    assert RealTimeClock(10.0).link_us(5_000_000) == 500_000  # timeouts scale with the speed-up
    assert ManualClock().link_us(123) == 123
    assert AsFastAsPossibleClock().delay_s(10**12) == 0.0
    m = ManualClock()
    assert m.advance(2500) == 2500 and m.delay_s(10**9) == 0.0
    with pytest.raises(ValueError):
        m.advance(-1)
    assert make_clock("max").speedup is None and make_clock(4).speedup == 4.0
    with pytest.raises(ValueError):
        RealTimeClock(0.0)


def test_batched_plain_steps_fly_exactly_the_step_by_step_trajectory(default_vehicle, monkeypatch):
    # Takeoff, a hover, a launch (recoil pulse, the rocket's flight, the monitor), a landing:
    # the batched run and one forced to look after every step end in the same floats.
    from sitl.autopilot.modes import ModeId

    def fly(batched: bool):
        sim = Simulation(default_vehicle, scenario="ground", seed=5)
        if not batched:
            monkeypatch.setattr(sim, "_plain_steps_due", lambda limit: 0)
        assert sim.commands.set_mode(ModeId.GUIDED).ok and sim.commands.arm().ok and sim.commands.takeoff(20.0).ok
        sim.step(15000)
        assert sim.launch(70.0).accepted
        sim.step(8000)
        assert sim.commands.set_mode(ModeId.LAND).ok
        sim.step(30000)
        return sim
    a, b = fly(True), fly(False)
    assert a.state == b.state and a.t_us == b.t_us
    assert a.rocket == b.rocket and a.launch_monitor.report == b.launch_monitor.report
    assert a.state.landed and a.launch_monitor.report.complete


def test_batched_steps_in_wind_and_turbulence_are_the_step_by_step_ones(default_vehicle, monkeypatch):
    # The air is sampled at 100 Hz and held between samples; a gust changes it every step.
    def fly(batched: bool):
        sim = Simulation(default_vehicle, scenario="hover50", seed=11)
        for name, value in (("SIM_WIND_SPD", 6.0), ("SIM_WIND_DIR", 40.0), ("SIM_WIND_TURB", 1.5)):
            sim.params.set(name, value)
        if not batched:
            monkeypatch.setattr(sim, "_plain_steps_due", lambda limit: 0)
        sim.step(3000)
        sim.params.set("SIM_GUST_SPD", 4.0)
        sim.params.set("SIM_GUST_TIME", 800)
        sim.step(2000)
        assert sim.launch(60.0).accepted
        sim.step(5000)
        return sim
    a, b = fly(True), fly(False)
    assert a.state == b.state and a.world.wind_ned_mps == b.world.wind_ned_mps
    assert a.launch_monitor.report == b.launch_monitor.report
    assert math.hypot(*a.world.wind_ned_mps[:2]) > 1.0
