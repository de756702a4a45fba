"""Motors (RASP .eng files, synthetic curves) and the powered rocket's flight."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from sitl.physics.motor import MotorError, load_eng, parse_eng, synthetic
from sitl.physics.rocket_flight import RocketBody, fly_from_ground, rail_acceleration

J360 = Path(__file__).resolve().parents[2] / "sitl" / "config" / "motors" / "Cesaroni_J360.eng"
G = 9.80665


def test_a_published_curve_reads_and_keeps_its_books():
    m = load_eng(J360)
    assert m.designation == "J360SM" and m.maker == "CTI" and m.diameter_m == 0.054 and m.length_m == 0.321
    assert m.times_s[0] == 0.0 and m.thrust_n[0] == 0.0 and m.thrust_n[-1] == 0.0  # (0, 0) added
    # The header's class: a J (640-1280 N·s), 1016 N·s by its name; the trapezoids give 1013.
    assert m.total_impulse_ns == pytest.approx(1016, rel=0.005)
    assert m.burn_time_s == 2.975
    assert m.mass(0.0) == 1.104 and m.mass(10.0) == pytest.approx(1.104 - 0.606)
    half = next(t for t in (i * 0.001 for i in range(3000)) if m.impulse(t) >= m.total_impulse_ns / 2)
    assert m.mass(half) == pytest.approx(1.104 - 0.303, abs=0.001)  # half the impulse, half the propellant
    assert m.thrust(1.3) == pytest.approx(400.973) and m.thrust(-1) == 0.0 == m.thrust(3.0)


@pytest.mark.parametrize("text,needle", [
    ("J360 54 321 P 0.6\n0.1 100\n", "expected the header"),
    ("J360 54 321 P 1.6 1.1 CTI\n0.1 100\n0.2 0\n", "0 < propellant mass < total mass"),
    ("J360 54 321 P 0.6 1.1 CTI\n0.1 100\n0.05 50\n0.2 0\n", "x.eng:3: time 0.05 s does not follow 0.1 s"),
    ("J360 54 321 P 0.6 1.1 CTI\n0.1 abc\n", "x.eng:2: expected two numbers"),
    ("J360 54 321 P 0.6 1.1 CTI\n0.1 100\n0.2 50\n", "must end at zero thrust"),
    ("; only comments\n", "no motor in the file"),
])
def test_bad_motor_files_name_the_line(text, needle):
    with pytest.raises(MotorError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        parse_eng(text, "x.eng")


def test_a_synthetic_motor_delivers_its_impulse():
    for shape in ("flat", "progressive", "regressive"):
        m = synthetic("H200-synthetic", 300.0, 1.5, 0.15, 0.3, shape)
        assert m.total_impulse_ns == pytest.approx(300.0) and m.burn_time_s == 1.5 and m.source == "synthetic"
    with pytest.raises(MotorError, match="shape"):
        synthetic("x", 1, 1, 0.1, 0.2, "square")


def test_the_rail_exit_speed_of_a_constant_thrust_is_sqrt_2aL():
    # 2000 N·s over 10 s, flat after a 0.5 s rise: a plateau of 2000 / 9.5 N on 1 kg, on a
    # horizontal rail without friction (the propellant is a gram: the mass stays 1 kg).
    m = synthetic("flat", 2000.0, 10.0, 0.001, 0.002, "flat")
    body = RocketBody(0.998, 0.05, 0.0, m)
    a = 2000.0 / 9.5 / 1.0
    r = fly_from_ground(body, 2.0, 0.0, friction=0.0, dt_s=1e-4)
    # The 5 % rise of the synthetic curve: the exit time from s = ∫∫ a; compare with √(2 a L) corrected
    # by the ramp (t_r = 0.5 s, far longer than the exit time, so the thrust is a ramp a t / t_r).
    t_r = 0.5
    t_exit = (6.0 * 2.0 * t_r / a) ** (1.0 / 3.0)
    assert t_exit < t_r
    assert r.rail_exit_speed_mps == pytest.approx(a * t_exit ** 2 / (2 * t_r), rel=1e-3)
    # With a curve that is flat from the start, the textbook √(2 a L) (horizontal: gravity is normal).
    from sitl.physics.motor import Motor
    a = 200.0
    flat = Motor("flat", (0.0, 1e-9, 10.0, 10.0 + 1e-9), (200.0, 200.0, 200.0, 0.0), 0.001, 0.002)
    r = fly_from_ground(RocketBody(0.998, 0.05, 0.0, flat), 2.0, 0.0, dt_s=1e-4)
    assert r.rail_exit_speed_mps == pytest.approx(math.sqrt(2 * a * 2.0), rel=1e-3)


def test_friction_and_gravity_act_along_the_rail():
    flat = synthetic("f", 100.0, 1.0, 0.01, 0.02)
    body = RocketBody(0.98, 0.05, 0.0, flat)
    t = 0.5  # in the flat part: thrust 100/0.95 N
    thrust = flat.thrust(t)
    m = body.mass(t)
    # 30° up: g sin 30 along, g cos 30 normal.
    u = (math.cos(math.radians(30)), 0.0, -0.5)
    assert rail_acceleration(t, body, u, G, 0.2) == pytest.approx(thrust / m - 0.2 * G * math.cos(math.radians(30))
                                                                  - G * 0.5)


def test_vertical_burnout_speed_is_the_rocket_equation_without_drag():
    # Constant thrust, mass falling linearly: v_b = v_e ln(m0/mf) − g t_b with v_e = I / m_prop.
    from sitl.physics.motor import Motor
    t_b, thrust, prop = 2.0, 300.0, 0.3
    motor = Motor("c", (0.0, 1e-9, t_b, t_b + 1e-9), (thrust, thrust, thrust, 0.0), prop, 0.5)
    body = RocketBody(1.0, 0.05, 0.0, motor)
    r = fly_from_ground(body, 0.01, 90.0, dt_s=1e-3)
    m0, mf = 1.5, 1.2
    ve = thrust * t_b / prop
    v_b = ve * math.log(m0 / mf) - G * t_b
    assert r.burnout_speed_mps == pytest.approx(v_b, rel=1e-3)
    # Then a vertical coast: apogee = h_b + v_b² / 2g.
    assert r.apogee_time_s == pytest.approx(t_b + v_b / G, rel=2e-3)


def test_a_tube_launch_from_the_hover_fires_the_motor_and_the_vehicle_recovers():
    from sitl.config import load_vehicle
    from sitl.physics.recoil import tube
    from sitl.runtime.simulation import Simulation
    cfg = load_vehicle("j360")
    v = cfg.vehicle
    sim = Simulation(v, scenario="hover50", param_overrides=cfg.param_overrides, seed=1)
    sim.run_for(1.0)
    out = sim.launch(0.0)  # 0: the configured motor, not a velocity
    assert out.accepted and out.report.model == "tube"
    r = out.report
    # The exit speed is the tube phase's result; the same integration as rocket_flight's rail.
    u = (math.cos(math.radians(30)), 0.0, -math.sin(math.radians(30)))  # level hover, yaw 0
    t_exit, v_exit, thrust_j, friction_j, peak = tube.tube_phase(v, u)
    assert r.rocket_speed_mps == pytest.approx(v_exit) and r.tube_exit_s == pytest.approx(t_exit, abs=1e-6)
    assert 10.0 < v_exit < 30.0 and 0.03 < t_exit < 0.2 and peak == pytest.approx(560.653, rel=0.01)
    # What the vehicle feels, by hand: the rocket's weight across the axis, friction forward, plume back.
    m_r, g = v.rocket.mass_kg, v.gravity_mps2
    g_perp_n = math.sqrt(g * g - (g * u[2]) ** 2)
    axial = friction_j - v.launcher.plume_fraction * thrust_j
    assert friction_j == pytest.approx(v.launcher.tube_friction * g_perp_n * sum(
        (v.rocket.dry_mass_kg + v.rocket.motor.mass(k * 1e-4)) * 1e-4 for k in range(int(t_exit / 1e-4))), rel=0.01)
    # The guide carries the rocket's weight as its propellant burns away (about 1 % over the phase).
    support = g_perp_n * sum((v.rocket.dry_mass_kg + v.rocket.motor.mass((k + 0.5) * 1e-4)) * 1e-4
                             for k in range(int(t_exit / 1e-4)))
    assert support == pytest.approx(m_r * g_perp_n * t_exit, rel=0.02)
    expected = math.hypot(support, axial)  # the two are perpendicular
    assert r.launcher_impulse_ns == pytest.approx(expected, rel=2e-3)
    assert sim.rocket is None  # still in the tube
    while sim.rocket is None:
        sim.step(1)
    assert sim.launch_monitor.report.t_launch_s + t_exit == pytest.approx(sim.t_s, abs=0.0011)
    assert sim.rocket.in_flight
    vr = sim.rocket.vel_ned_mps
    rel = tuple(vr[i] - sim.state.vel_ned_mps[i] for i in range(3))
    assert math.sqrt(sum(x * x for x in rel)) == pytest.approx(v_exit, rel=0.05)  # it left at its exit speed
    assert sim.run_until(lambda s: s.launch_monitor.report.complete, 200.0)
    r = sim.launch_monitor.report
    assert r.recovery_time_s is not None and not r.crashed
    # The rocket's weight sliding forward pitches the vehicle nose down before the exit (see the
    # next test): it leaves below its 30°, climbs above the hover and lands kilometres out.
    assert r.max_pitch_excursion_deg > 5.0
    assert r.rocket_apogee_m > 60 and r.rocket_max_speed_mps > 200 and r.rocket_impact_ned_m[0] > 1000
    assert r.rocket_range_m > 500 and abs(r.rocket_impact_ned_m[1]) < 0.01 * r.rocket_range_m  # along the heading
    # A given velocity still launches impulsively (the momentum model).
    sim.reset("hover50")
    sim.run_for(0.5)
    assert sim.launch(40.0).report.model == "momentum"


def test_a_vehicle_file_with_a_bad_motor_names_the_key(tmp_path):
    from sitl.config import load_vehicle
    from sitl.errors import ConfigError
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: j360\nname: bad\nrocket: {motor: nosuch.eng}\n")
    with pytest.raises(ConfigError, match="rocket.motor: nosuch.eng: no such motor file"):
        load_vehicle(bad)
    heavy = tmp_path / "heavy.yaml"
    heavy.write_text("base: j360\nname: heavy\nrocket: {mass_kg: 1.0}\n")
    with pytest.raises(ConfigError, match="must weigh less than the whole rocket"):
        load_vehicle(heavy)


@pytest.mark.parametrize("plume", [0.0, 0.05, 0.3])
def test_the_tube_conserves_vehicle_rocket_and_exhaust_momentum(plume):
    # Along the launcher's axis, vehicle + rocket + exhaust change momentum only by gravity's
    # pull on the rocket along the axis: the guide, friction and plume are internal.  The test
    # integrates the exhaust's momentum itself (each burned gram leaves at the rocket's speed
    # less the exhaust speed), with a finer step than the model's.
    from dataclasses import replace

    from sitl.config import load_vehicle
    from sitl.core.frames import body_to_ned
    from sitl.physics.launch_physics import LaunchSettings
    from sitl.physics.model import VehicleState
    from sitl.physics.recoil import tube

    base = load_vehicle("j360").vehicle
    params = replace(base, launcher=replace(base.launcher, plume_fraction=plume))
    state = VehicleState(pos_ned_m=(0.0, 0.0, -50.0))
    settings = LaunchSettings("tube", params.launcher.recoil_fraction, 0.0, 10.0)
    sep = tube.separate(state, None, settings, params, 1000)
    u = body_to_ned(state.q_wxyz, params.launcher.direction_frd())
    t_exit, v_exit, thrust_j, friction_j, _ = tube.tube_phase(params, u)
    body = tube.body_of(params)
    g, mu = params.gravity_mps2, params.launcher.tube_friction
    # The vehicle's axial impulse: the load profile the simulation applies, step by step (the last
    # step partial), against the tube integration's friction and plume impulses.
    rec = sep.recoil
    j_vehicle = 0.0
    for k, (f, _) in enumerate(rec.profile):
        step_s = min(rec.profile_step_us, rec.duration_us - k * rec.profile_step_us) * 1e-6
        j_vehicle += sum(f[i] * u[i] for i in range(3)) * step_s
    assert j_vehicle == pytest.approx(friction_j - plume * thrust_j, rel=5e-3, abs=1e-3)
    # The rocket and its exhaust, integrated here.
    dt = 1e-6
    t = v = 0.0
    p_exhaust = gravity_j = 0.0
    g_along = g * u[2]
    while t < t_exit:
        m0, m1 = body.mass(t), body.mass(t + dt)
        v_e = body.motor.thrust(t + 0.5 * dt) * dt / (m0 - m1) if m0 > m1 else 0.0
        p_exhaust += (m0 - m1) * (v - v_e)
        gravity_j += m0 * g_along * dt
        v += rail_acceleration(t + 0.5 * dt, body, u, g, mu) * dt
        t += dt
    assert v == pytest.approx(v_exit, rel=1e-3)
    p_exhaust += plume * thrust_j              # the plume's share went into the airframe
    p_rocket = body.mass(t_exit) * v_exit
    total = j_vehicle + p_rocket + p_exhaust
    assert total == pytest.approx(gravity_j, abs=3e-3 * thrust_j)
    assert abs(p_rocket) > 10.0 and abs(gravity_j) > 0.1    # a real exchange, a real gravity term


def test_drag_against_mach_interpolates_and_a_transonic_rise_costs_height():
    motor = load_eng(J360)
    flat = RocketBody(1.5, 0.054, 0.5, motor)
    table = RocketBody(1.5, 0.054, 0.5, motor, ((0.0, 0.5), (0.8, 0.5), (1.05, 0.9), (1.5, 0.7)))
    assert table.cd_at(0.4) == 0.5 and table.cd_at(0.925) == pytest.approx(0.7)
    assert table.cd_at(1.25) == pytest.approx(0.8111111, rel=1e-6) and table.cd_at(3.0) == 0.7
    # A table that is constant is the constant C_d, to the last digit of the flight.
    same = RocketBody(1.5, 0.054, 0.5, motor, ((0.0, 0.5), (2.0, 0.5)))
    a, b = fly_from_ground(flat, 1.5, 85.0), fly_from_ground(same, 1.5, 85.0)
    assert a.apogee_m == b.apogee_m and a.impact_range_m == b.impact_range_m
    # The J360 in 1.5 kg passes Mach 1 (about 1.1): the transonic rise takes height.
    c = fly_from_ground(table, 1.5, 85.0)
    assert a.max_mach > 1.05 and c.apogee_m < a.apogee_m - 50.0 and c.max_speed_mps < a.max_speed_mps


def test_a_mach_table_in_the_vehicle_file(tmp_path):
    from sitl.config import load_vehicle
    from sitl.errors import ConfigError
    from sitl.physics.recoil import tube
    good = tmp_path / "good.yaml"
    good.write_text("base: j360\nname: good\nrocket: {drag_area_mach_m2: [[0.0, 0.0011], [0.9, 0.0012], "
                    "[1.2, 0.002]]}\n")
    v = load_vehicle(good).vehicle
    body = tube.body_of(v)
    # C_d·A back from the body's reference area and C_d table, at the table's points and between.
    assert body.area_m2 * body.cd_at(0.0) == pytest.approx(0.0011)
    assert body.area_m2 * body.cd_at(1.2) == pytest.approx(0.002)
    assert body.area_m2 * body.cd_at(1.05) == pytest.approx(0.0016)
    for text, needle in (("[[0.5, 0.001], [0.4, 0.002]]", "x must increase"),
                         ("[[0.0, -1.0]]", "must be >= 0"),
                         ("[[0.0]]", "expected a pair"),
                         ("0.5", "expected a list of [x, y] pairs")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(f"base: j360\nname: bad\nrocket: {{drag_area_mach_m2: {text}}}\n")
        with pytest.raises(ConfigError, match=r"rocket\.drag_area_mach_m2.*" + needle.replace("[", r"\[")):
            load_vehicle(bad)
    ballistic = tmp_path / "ballistic.yaml"
    ballistic.write_text("base: default\nname: b\nrocket: {drag_area_mach_m2: [[0.0, 0.001]]}\n")
    with pytest.raises(ConfigError, match="a Mach table is for a rocket with a motor"):
        load_vehicle(ballistic)


def test_the_rocket_sliding_forward_in_its_tube_turns_the_vehicle_more_as_it_goes():
    # The guide carries the rocket's weight where the rocket is: from the mount to the muzzle, so
    # the weight's moment about the vehicle's centre of mass grows with the travel (s ≈ ½ a t²).
    from sitl.config import load_vehicle
    from sitl.physics.launch_physics import LaunchSettings
    from sitl.physics.model import VehicleState
    from sitl.physics.recoil import tube

    params = load_vehicle("j360").vehicle
    la = params.launcher
    sep = tube.separate(VehicleState(pos_ned_m=(0.0, 0.0, -50.0)), None, LaunchSettings("tube", 0.05, 0.0, 10.0),
                        params, 1000)
    rec = sep.recoil
    points = [p for _, p in rec.profile]
    u = la.direction_frd()
    travel = [sum((p[i] - la.mount_frd_m[i]) * u[i] for i in range(3)) for p in points]
    assert travel[0] < 0.01 and travel[-1] == pytest.approx(la.tube_length_m, abs=0.05)
    assert all(b >= a for a, b in zip(travel, travel[1:]))
    # The pitch moment (level vehicle: the body frame is NED here) from the weight carried forward.
    moments = [rec.wrench((1.0, 0.0, 0.0, 0.0), 1.0, k * rec.profile_step_us).torque_frd_nm[1]
               for k in range(len(rec.profile))]
    m_r, g = params.rocket.mass_kg, params.gravity_mps2
    assert moments[-1] < moments[0] - 0.5 * m_r * g * la.tube_length_m * u[0]   # nose down, growing
    # Through the simulation: the vehicle pitches down more than with the load held at the mount.
    from dataclasses import replace

    from sitl.runtime.simulation import Simulation

    def pitch_rate(profile: bool) -> float:
        sim = Simulation(params, scenario="hover50", autopilot=False, seed=1)
        assert sim.launch(0.0).accepted
        if not profile:
            sim._recoil = replace(sim._recoil, profile=())
        sim.step(int(rec.duration_us // 1000) + 1)
        return sim.state.omega_frd_radps[1]
    moving, fixed = pitch_rate(True), pitch_rate(False)
    assert moving < fixed - 0.5


def test_a_synthetic_motor_in_the_vehicle_file_says_so_and_fires(tmp_path):
    from sitl.config import load_vehicle
    from sitl.errors import ConfigError
    from sitl.runtime.simulation import Simulation
    f = tmp_path / "syn.yaml"
    f.write_text("base: j360\nname: syn\nrocket:\n  motor: ''\n  synthetic_motor: {designation: K-class, "
                 "total_impulse_ns: 1500, burn_time_s: 2.0, propellant_kg: 0.8, total_kg: 1.3, shape: regressive}\n")
    v = load_vehicle(f).vehicle
    m = v.rocket.motor
    assert "synthetic" in m.designation and m.source == "synthetic"
    assert m.total_impulse_ns == pytest.approx(1500.0, rel=1e-9) and m.burn_time_s == pytest.approx(2.0)
    assert m.thrust(0.2) > m.thrust(1.8)      # regressive
    sim = Simulation(v, scenario="hover50", seed=2)
    out = sim.launch(0.0)
    assert out.accepted and out.report.model == "tube" and 10.0 < out.report.rocket_speed_mps < 40.0
    for text, needle in (("{designation: x, total_impulse_ns: 100, burn_time_s: 1, propellant_kg: 0.1, "
                          "total_kg: 0.2, shape: boost}", "rocket.synthetic_motor.shape"),
                         ("{designation: x, total_impulse_ns: 100, burn_time_s: 1, propellant_kg: 0.3, "
                          "total_kg: 0.2}", "0 < propellant < total mass")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(f"base: j360\nname: bad\nrocket: {{motor: '', synthetic_motor: {text}}}\n")
        with pytest.raises(ConfigError, match=needle):
            load_vehicle(bad)
    both = tmp_path / "both.yaml"
    both.write_text("base: j360\nname: both\nrocket: {synthetic_motor: {designation: x, total_impulse_ns: 100, "
                    "burn_time_s: 1, propellant_kg: 0.1, total_kg: 0.2}}\n")
    with pytest.raises(ConfigError, match="not both"):
        load_vehicle(both)


def test_a_rocket_described_by_its_diameter_and_drag_coefficient(tmp_path):
    from sitl.config import load_vehicle
    from sitl.errors import ConfigError
    f = tmp_path / "d.yaml"
    f.write_text("base: j360\nname: d\nrocket: {diameter_m: 0.054, drag_coefficient: 0.45, "
                 "cd_mach: [[0.0, 0.45], [1.1, 0.8]]}\n")
    r = load_vehicle(f).vehicle.rocket
    area = math.pi * 0.027 ** 2
    assert r.drag_area_m2 == pytest.approx(0.45 * area)
    assert [m for m, _ in r.drag_area_mach_m2] == [0.0, 1.1]
    assert [c for _, c in r.drag_area_mach_m2] == pytest.approx([0.45 * area, 0.8 * area])
    for text, needle in (("{diameter_m: 0.05}", "give rocket.drag_coefficient or rocket.cd_mach"),
                         ("{drag_coefficient: 0.5}", "needs rocket.diameter_m")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(f"base: j360\nname: bad\nrocket: {text}\n")
        with pytest.raises(ConfigError, match=needle):
            load_vehicle(bad)
