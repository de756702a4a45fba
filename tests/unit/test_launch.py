"""The launch: separation, both recoil models, the rocket's flight, interlocks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl.core.frames import body_to_ned, quat_from_euler
from sitl.physics.launch_physics import resolve_settings, separate
from sitl.physics.model import QuadModel, VehicleState
from sitl.runtime.simulation import Simulation

G = 9.81


def _hover_sim(vehicle, altitude_m=50.0):
    m = QuadModel.create(vehicle, True)
    sim = Simulation(vehicle, autopilot=False, initial_state=VehicleState(
        pos_ned_m=(0.0, 0.0, -altitude_m), rotor_radps=m.hover_rotor_speeds()))
    sim.armed = True
    sim.set_throttle(m.hover_throttles())
    return sim


def _momenta(vehicle, state, rocket_pos, rocket_vel, quad_loaded, omega_rocket=None):
    """Linear and angular momentum (about the NED origin) of the bodies."""
    if quad_loaded:
        mp = vehicle.mass_properties(True)
        bodies = [(mp.mass_kg, mp.inertia_kgm2, state.pos_ned_m, state.vel_ned_mps, state.omega_frd_radps)]
    else:
        rod = vehicle.rocket.mass_kg * vehicle.rocket.length_m ** 2 / 12
        u = np.array(vehicle.launcher.direction_frd())
        i_rod = rod * (np.eye(3) - np.outer(u, u))
        bodies = [(vehicle.quad_mass_kg, vehicle.quad_inertia_kgm2, state.pos_ned_m, state.vel_ned_mps,
                   state.omega_frd_radps),
                  (vehicle.rocket.mass_kg, i_rod, rocket_pos, rocket_vel, omega_rocket)]
    p, lz = np.zeros(3), np.zeros(3)
    for m, inertia, pos, vel, w in bodies:
        p += m * np.array(vel)
        spin = np.array(body_to_ned(state.q_wxyz, np.array(inertia) @ np.array(w)))
        lz += m * np.cross(pos, vel) + spin
    return p, lz


@pytest.mark.parametrize("fraction", [1.0, 0.05])
def test_momentum_model_conserves_linear_and_angular_momentum(default_vehicle, fraction):
    v = default_vehicle
    s0 = VehicleState(pos_ned_m=(3.0, -2.0, -40.0), vel_ned_mps=(1.5, -0.7, 0.3),
                      q_wxyz=quat_from_euler(0.1, -0.2, 0.7), omega_frd_radps=(0.3, -0.4, 0.2),
                      rotor_radps=(400.0,) * 4)
    settings = resolve_settings(v.launcher, "momentum", fraction, 0.0)
    sep = separate(s0, 60.0, settings, v, 1000)
    assert sep.recoil is None  # impulsive
    p0, l0 = _momenta(v, s0, None, None, True)
    p1, l1 = _momenta(v, sep.quad, sep.rocket.pos_ned_m, sep.rocket.vel_ned_mps, False, s0.omega_frd_radps)
    # The exhaust carries the rest of the rocket's momentum gain, along the launcher axis
    # from the rocket's position.
    u = np.array(body_to_ned(s0.q_wxyz, v.launcher.direction_frd()))
    exhaust_p = -sep.exhaust_impulse_ns * u
    exhaust_l = np.cross(sep.rocket.pos_ned_m, exhaust_p)
    assert np.max(np.abs(p1 + exhaust_p - p0)) < 1e-9
    assert np.max(np.abs(l1 + exhaust_l - l0)) < 1e-9
    # The rocket leaves at 60 m/s relative to the quadcopter along the launcher axis
    # (up to the rotation of the mount point).
    rel = np.array(sep.rocket.vel_ned_mps) - np.array(sep.quad.vel_ned_mps)
    assert np.dot(rel, u) == pytest.approx(60.0, abs=0.05)


def test_offset_mount_gives_the_expected_pitch_kick(default_vehicle):
    v = default_vehicle
    s0 = VehicleState(pos_ned_m=(0.0, 0.0, -50.0))
    settings = resolve_settings(v.launcher, "momentum", 1.0, 0.0)
    sep = separate(s0, 60.0, settings, v, 1000)
    j = sep.launcher_impulse_ns
    assert j == pytest.approx(60.0 * 1.0 * 4.0 / 5.0)  # J = v f m_r m_q / (m_q + f m_r)
    r_z = v.launcher.mount_frd_m[2]
    # r × (−J u) = (0, −r_z J, 0): a nose-down pitch rate of r_z J / I_yy.
    assert sep.quad.omega_frd_radps[1] == pytest.approx(-r_z * j / 0.06, rel=1e-12)
    assert sep.quad.omega_frd_radps[0] == pytest.approx(0.0, abs=1e-15)
    assert sep.quad.vel_ned_mps[0] == pytest.approx(-j / 4.0)


def test_momentum_pulse_delivers_the_same_impulse(frictionless_vehicle):
    sim = _hover_sim(frictionless_vehicle)
    out = sim.launch(60.0, recoil_fraction=1.0, pulse_duration_s=0.0505)
    assert out.accepted
    sim.step(51)  # 50.5 steps of pulse: the last step carries half the force
    # Horizontal momentum change of the quadcopter = −J (its thrust is vertical to
    # first order over 51 ms: the pitch kick tilts it by a fraction of a degree).
    assert sim.state.vel_ned_mps[0] * 4.0 == pytest.approx(-out.report.launcher_impulse_ns, rel=2e-2)


def test_thesis_model_jump_speed_and_acceleration(thesis_vehicle):
    sim = _hover_sim(thesis_vehicle)
    v_r = 57.5
    vq = math.sqrt(v_r ** 2 / 4 - 735.75)
    out = sim.launch(v_r)
    assert out.accepted and out.report.quad_speed_mps == pytest.approx(vq)
    v0 = np.array(sim.state.vel_ned_mps)
    assert math.hypot(v0[0], v0[1]) == pytest.approx(math.cos(math.radians(30)) * vq, rel=1e-12)
    assert v0[2] == pytest.approx(-0.5 * vq)  # up, as the study's Eq. 55 has it
    assert math.degrees(sim.state.euler_rad()[1]) == pytest.approx(30.0)
    sim.step()
    a = (np.array(sim.state.vel_ned_mps) - v0) / (sim.dt_us * 1e-6)
    # Backward, toward the recoil: g sin30° + F_r cos30°/m_q = 4.905 + 0.75 v_q0.
    assert a[0] == pytest.approx(-(4.905 + 0.75 * vq), rel=1e-9)
    assert a[1] == pytest.approx(0.0, abs=1e-12)
    # Eq. 50 evaluated: z̈' = −1.314 − 0.433 v_q0 (down), not the printed +0.46 v_q0 − 1.31.
    assert -a[2] == pytest.approx(G * math.cos(math.radians(30)) - G - 0.5 * math.cos(math.radians(30)) * vq,
                                  rel=1e-9)
    assert sim.open_loop and max(abs(w) for w in sim.state.omega_frd_radps) < 1e-12


def test_thesis_model_refuses_below_the_minimum_with_the_reason(thesis_vehicle):
    sim = _hover_sim(thesis_vehicle)
    before = sim.state
    out = sim.launch(54.2)
    assert not out.accepted and out.refusal.code == "infeasible"
    assert "54.2494" in out.refusal.reason and not out.refusal.temporary
    assert sim.state == before and sim.rocket_loaded
    assert sim.launch(54.25).accepted


@pytest.mark.parametrize("speed,code", [(float("nan"), "not_finite"), (float("inf"), "not_finite"),
                                        (0.0, "not_positive"), (-5.0, "not_positive"),
                                        (3.0e38, "too_fast"), (501.0, "too_fast")])
def test_bad_velocities_are_refused(default_vehicle, speed, code):
    sim = _hover_sim(default_vehicle)
    out = sim.launch(speed)
    assert not out.accepted and out.refusal.code == code and sim.rocket_loaded


def test_interlocks_no_rocket_disarmed_on_ground(default_vehicle):
    sim = _hover_sim(default_vehicle)
    assert sim.launch(60.0).accepted
    again = sim.launch(60.0)
    assert again.refusal.code == "no_rocket"
    sim2 = _hover_sim(default_vehicle)
    sim2.armed = False
    assert sim2.launch(60.0).refusal.code == "disarmed"
    ground = Simulation(default_vehicle, autopilot=False)
    ground.armed = True
    out = ground.launch(60.0)
    assert out.refusal.code == "on_ground" and out.refusal.temporary


def test_bad_override_is_refused(default_vehicle):
    sim = _hover_sim(default_vehicle)
    assert sim.launch(60.0, recoil_fraction=1.5).refusal.code == "bad_setting"
    assert sim.launch(60.0, model="cannon").refusal.code == "bad_setting"
    assert sim.rocket_loaded


def test_hover_thrust_drops_by_a_fifth_and_the_vehicle_climbs(frictionless_vehicle):
    loaded = QuadModel.create(frictionless_vehicle, True)
    empty = QuadModel.create(frictionless_vehicle, False)
    thrust = lambda m: -m.rotors.wrench(m.hover_rotor_speeds())[0][2]
    assert thrust(empty) / thrust(loaded) == pytest.approx(0.8, rel=1e-12)
    sim = _hover_sim(frictionless_vehicle)
    # A gentle, impulsive launch so the recoil does not matter; throttles stay at 5 kg hover.
    assert sim.launch(1.0, recoil_fraction=1e-6, pulse_duration_s=0.0).accepted
    sim.run_for(1.0)
    # Net force 5 g − 4 g on 4 kg: a = g/4 upward.
    assert -sim.state.vel_ned_mps[2] == pytest.approx(G / 4, rel=1e-3)


def test_rocket_flies_ballistically_to_its_impact_point(thesis_vehicle):
    sim = _hover_sim(thesis_vehicle)
    sim.launch(60.0)
    h = -sim.rocket.pos_ned_m[2]
    sim.run_for(4.0)
    assert not sim.rocket.in_flight and sim.rocket.pos_ned_m[2] == 0.0
    # No drag in the thesis vehicle: range = v √(2h/g).
    assert sim.rocket.pos_ned_m[0] == pytest.approx(60.0 * math.sqrt(2 * h / G), rel=1e-6)
    r = sim.launch_monitor.report
    assert r.rocket_range_m == pytest.approx(sim.rocket.pos_ned_m[0], rel=1e-9)


def test_thesis_model_report_says_the_vehicle_reached_the_ground(thesis_vehicle):
    sim = _hover_sim(thesis_vehicle)
    sim.launch(60.0)
    sim.run_for(10.0)
    r = sim.launch_monitor.report
    assert r.ground_contact_s is not None and r.ground_contact_s < 10.0 and r.crashed
    assert any("reached the ground" in n for n in r.notes)
