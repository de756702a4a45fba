"""The world around the vehicle: drag, wind, turbulence, sensors, the estimate, faults, crashes.

Socket-free, on the simulation's own clock.  Expected values come from the
physics (a force balance solved here independently), the models' statistics,
or ArduCopter's behaviour.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from sitl.autopilot.events import StatusText
from sitl.autopilot.modes import ModeId
from sitl.core.frames import euler_from_quat, quat_from_euler
from sitl.core.geo import LocalFrame
from sitl.core.params import ParamStore
from sitl.physics import sensors as sensor_models
from sitl.physics import wind
from sitl.physics.model import QuadModel, VehicleState
from sitl.runtime import sensor_suite
from sitl.runtime.sensor_suite import SensorSuite
from sitl.runtime.simulation import DEFAULT_HOME, Simulation
from sitl.runtime.world import World, world_params


def _texts(sim):
    return [e.text for e in sim.drain_events() if isinstance(e, StatusText)]


def _tilt_deg(q):
    r, p, _ = euler_from_quat(q)
    return math.degrees(math.acos(math.cos(r) * math.cos(p)))


def _hover(vehicle, seed=1, **params):
    sim = Simulation(vehicle, scenario="hover50", seed=seed)
    for name, value in params.items():
        sim.params.set(name, value)
    return sim


# --- drag and wind ----------------------------------------------------------------------------

def _predicted_pitch_in_wind(vehicle, wind_mps):
    """Solve thrust T and pitch θ of the steady hover in a wind from the north, from the
    documented drag coefficients and the rotor's thrust coefficient (not the simulator's code)."""
    model = QuadModel.create(vehicle, rocket_loaded=True)
    m, g = model.mass.mass_kg, vehicle.gravity_mps2
    a = vehicle.aero
    kt = model.rotors.thrust_coeff

    def residual(z):
        thrust, theta = z
        # Nose down by θ: body x = (c, 0, s) and body z = (−s, 0, c) in NED.  The air moves
        # south, so the vehicle moves north through it at +wind: u = wind c, w = −wind s.
        c, s = math.cos(theta), math.sin(theta)
        u, w = wind_mps * c, -wind_mps * s
        sum_omega = 4.0 * math.sqrt(max(thrust, 0.0) / (4.0 * kt))
        fx = -(a.linear_drag_frd_n_per_mps[0] * u + a.quadratic_drag_frd_n_per_mps2[0] * abs(u) * u
               + a.rotor_drag_xy_n_per_radps_mps * sum_omega * u)
        fz = -(a.linear_drag_frd_n_per_mps[2] * w + a.quadratic_drag_frd_n_per_mps2[2] * abs(w) * w
               + a.rotor_drag_z_n_per_radps_mps * sum_omega * w) - thrust
        # Back to NED: north = c fx − s fz, down = s fx + c fz; with gravity they balance.
        return [c * fx - s * fz, s * fx + c * fz + m * g]

    thrust, theta = fsolve(residual, [m * g, 0.1])
    return math.degrees(theta), thrust


def test_drag_force_matches_the_documented_coefficients(default_vehicle):
    from sitl.physics.rigid_body import aero_wrench
    a = default_vehicle.aero
    x = (0.0, 0.0, -50.0, 3.0, -2.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    sums = (2400.0, 0.0, 0.0)
    force, torque = aero_wrench(x, a, (0.0, 0.0, 0.0), sums)
    for i, v in enumerate((3.0, -2.0, 1.0)):
        k_rotor = a.rotor_drag_z_n_per_radps_mps if i == 2 else a.rotor_drag_xy_n_per_radps_mps
        expected = -(a.linear_drag_frd_n_per_mps[i] * v + a.quadratic_drag_frd_n_per_mps2[i] * abs(v) * v
                     + k_rotor * sums[0] * v)
        assert force[i] == pytest.approx(expected, rel=1e-12)
    assert torque == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)  # symmetric rotor sums: no moment
    # Moving with the air is no motion at all.
    force, _ = aero_wrench(x, a, (3.0, -2.0, 1.0), sums)
    assert force == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_hover_in_steady_wind_leans_into_it_by_the_drag_balance(default_vehicle):
    sim = _hover(default_vehicle, SIM_WIND_SPD=8.0, SIM_WIND_DIR=0.0, SIM_WIND_T=1)
    sim.run_for(40.0)
    pitch_deg = math.degrees(euler_from_quat(sim.state.q_wxyz)[1])
    expected_deg, _ = _predicted_pitch_in_wind(default_vehicle, 8.0)
    # Nose down (negative pitch) into the northerly wind.  0.05° covers the controller's
    # residual (yaw and roll trims, the estimate's tilt error) at steady state.
    assert expected_deg > 3.0
    assert -pitch_deg == pytest.approx(expected_deg, abs=0.05)
    # And it holds its position against 8 m/s.
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 0.5
    assert sim.state.altitude_m == pytest.approx(50.0, abs=0.5)


def test_wind_profile_and_direction_follow_ardupilots_conventions():
    assert wind.wind_vector_ned(10.0, 90.0) == pytest.approx((0.0, -10.0, 0.0), abs=1e-12)  # from east
    assert wind.wind_vector_ned(10.0, 0.0, 90.0) == pytest.approx((0.0, 0.0, -10.0), abs=1e-12)  # updraft
    assert wind.profile_scale(wind.PROFILE_SQUARE_LAW, 15.0, 60.0, 0.0) == pytest.approx(0.5)
    assert wind.profile_scale(wind.PROFILE_SQUARE_LAW, 100.0, 60.0, 0.0) == 1.0
    assert wind.profile_scale(wind.PROFILE_LINEAR, 70.0, 60.0, 0.01) == pytest.approx(1.1)
    assert wind.profile_scale(wind.PROFILE_NONE, 1.0, 60.0, 0.01) == 1.0


def test_turbulence_has_the_dryden_intensity_and_correlation_length():
    altitude_m, sigma, airspeed, dt = 3.0, 2.0, 10.0, 0.01
    scales = wind.dryden_scales(altitude_m, sigma)
    rng = np.random.default_rng(7)
    n = 200_000
    normals = rng.standard_normal((n, 3))
    x = (0.0, 0.0, 0.0)
    series = np.empty((n, 3))
    for i in range(n):
        x = wind.dryden_step(x, dt, airspeed, scales, tuple(normals[i]))
        series[i] = x
    series = series[2000:]  # past the start from calm
    # The sampling error of a standard deviation over T / (2 τ) independent stretches.
    for comp, s_exp, length in ((0, scales.sigma_u_mps, scales.length_u_m),
                                (2, scales.sigma_w_mps, scales.length_w_m)):
        tau_s = length / airspeed
        rel_err = 1.0 / math.sqrt(len(series) * dt / (2.0 * tau_s))
        assert np.std(series[:, comp]) == pytest.approx(s_exp, rel=3 * rel_err)
        # The autocorrelation one correlation length downstream is 1/e.
        lag = int(round(tau_s / dt))
        v = series[:, comp] - series[:, comp].mean()
        rho = float(np.dot(v[:-lag], v[lag:]) / np.dot(v, v))
        assert rho == pytest.approx(math.exp(-1.0), abs=3 * rel_err)
    # MIL-F-8785C at 10 ft: L_w = h, L_u = h / 0.185^1.2; σ_w = σ_u 0.185^0.4.
    assert scales.length_w_m == pytest.approx(10.0 / 3.28084)
    assert scales.length_u_m == pytest.approx(10.0 / (0.177 + 0.00823) ** 1.2 / 3.28084)
    assert scales.sigma_w_mps == pytest.approx(2.0 * (0.177 + 0.00823) ** 0.4)


def test_gust_is_one_minus_cosine():
    assert wind.gust_speed_mps(1.0, 6.0, 2.0) == pytest.approx(6.0)
    assert wind.gust_speed_mps(0.5, 6.0, 2.0) == pytest.approx(3.0)
    assert wind.gust_speed_mps(2.5, 6.0, 2.0) == 0.0


def test_the_world_is_reproducible_from_its_seed(default_vehicle):
    def run(seed):
        store = ParamStore(world_params(default_vehicle))
        store.set("SIM_WIND_TURB", 2.0)
        w = World(store, default_vehicle, np.random.default_rng(seed))
        return [w.update(t * 10_000, 50.0, 5.0) for t in range(300)]
    assert run(3) == run(3)
    assert run(3) != run(4)


# --- sensors ------------------------------------------------------------------------------------

def _suite(seed=5, **params):
    store = ParamStore(sensor_suite.PARAMS)
    for k, v in params.items():
        store.set(k, v)
    return SensorSuite(store, LocalFrame(DEFAULT_HOME), np.random.default_rng(seed))


def test_sensor_noise_has_the_parameters_standard_deviations():
    s = _suite(SIM_ACC1_RND=0.5, SIM_GYR1_RND=2.0, SIM_BARO_RND=0.3, SIM_GPS1_NOISE=0.4, SIM_GPS1_HZ=50)
    truth = VehicleState((0.0, 0.0, -50.0), q_wxyz=quat_from_euler(0.0, 0.0, 0.3))
    f = (0.0, 0.0, -9.80665)
    acc, gyro, alt, gps_n = [], [], [], []
    for i in range(20_000):
        r = s.sample(i * 2500, truth, f, (0.5,) * 4)
        acc.append(r.imu.accel_frd_mps2[0])
        gyro.append(r.imu.gyro_frd_radps[2])
        alt.append(r.baro.altitude_m)
        if r.gps is not None:
            gps_n.append(r.gps.pos_ned_m[0])
    # 20 000 draws: the standard deviation is within 1 % (3 σ of its sampling error); GPS 2 500 draws, 4.5 %.
    assert np.std(acc) == pytest.approx(0.5, rel=0.03)
    assert np.std(gyro) == pytest.approx(math.radians(2.0), rel=0.03)
    assert np.std(alt) == pytest.approx(0.3, rel=0.03)
    assert len(gps_n) >= 2400 and np.std(gps_n) == pytest.approx(0.4, rel=0.05)
    assert np.mean(acc) == pytest.approx(0.0, abs=0.02)
    # Below SIM_INS_THR_MIN (motors idle) the IMU is quiet, as ArduPilot's vibration noise.
    quiet = s.sample(10**9, truth, f, (0.05,) * 4).imu
    assert quiet.accel_frd_mps2 == pytest.approx(f, abs=1e-12)


def test_biases_glitches_and_failures_reach_the_readings():
    truth = VehicleState((0.0, 0.0, -50.0))
    f = (0.0, 0.0, -9.80665)
    s = _suite(SIM_ACC1_BIAS_X=0.2, SIM_GYR1_BIAS_Z=0.01, SIM_BARO_GLITCH=5.0, SIM_GPS1_GLTCH_Z=3.0)
    r = s.sample(0, truth, f, (0.5,) * 4)
    assert r.imu.accel_frd_mps2[0] == pytest.approx(0.2)
    assert r.imu.gyro_frd_radps[2] == pytest.approx(0.01)
    assert r.baro.altitude_m == pytest.approx(DEFAULT_HOME.alt_m + 50.0 + 5.0)
    assert r.gps.pos_ned_m[2] == pytest.approx(-53.0)
    s = _suite(SIM_GPS1_ENABLE=0, SIM_BARO_DISABLE=1)
    r = s.sample(0, truth, f, (0.5,) * 4)
    assert r.baro is None and r.gps.fix_type == sensor_models.FIX_NONE and r.gps.satellites == 0


def test_gps_solutions_arrive_late_by_the_lag():
    s = _suite(SIM_GPS1_LAG_MS=200, SIM_GPS1_HZ=10)
    got = []
    for i in range(400):  # 1 s at 400 Hz, moving north at 1 m/s
        t = i * 2500
        r = s.sample(t, VehicleState((t * 1e-6, 0.0, -50.0), (1.0, 0.0, 0.0)), (0.0, 0.0, -9.8), (0.5,) * 4)
        if r.gps is not None:
            got.append((t, r.gps.pos_ned_m[0]))
    assert len(got) == 10
    for t, north in got[2:]:  # from t = lag on (the first ones describe the start)
        assert north == pytest.approx(t * 1e-6 - 0.2, abs=1e-9)


def test_same_seed_same_sensors_and_different_seed_different(default_vehicle):
    def readings(seed):
        sim = _hover(default_vehicle, seed, SIM_ACC1_RND=0.3, SIM_WIND_TURB=1.0, SIM_WIND_SPD=3.0)
        out = []
        for _ in range(200):
            sim.step(1)
            out.append(sim.sensors.last.imu.accel_frd_mps2)
        return out, sim.state
    a, sa = readings(11)
    b, sb = readings(11)
    c, _ = readings(12)
    assert a == b and sa == sb
    assert a != c


# --- the estimate --------------------------------------------------------------------------------

NOISY = dict(SIM_ACC1_RND=0.3, SIM_GYR1_RND=0.5, SIM_BARO_RND=0.1, SIM_GPS1_NOISE=0.3, SIM_MAG_RND=5.0)


def _errors(sim, seconds):
    """Largest horizontal position, vertical position and attitude errors of the estimate (m, m, deg)."""
    worst = [0.0, 0.0, 0.0]
    for _ in range(int(seconds * 400)):
        sim.step(1)
        est, truth = sim.autopilot.state, sim.state
        worst[0] = max(worst[0], math.hypot(est.pos_ned_m[0] - truth.pos_ned_m[0],
                                            est.pos_ned_m[1] - truth.pos_ned_m[1]))
        worst[1] = max(worst[1], abs(est.pos_ned_m[2] - truth.pos_ned_m[2]))
        dq = abs(sum(a * b for a, b in zip(est.q_wxyz, truth.q_wxyz)))
        worst[2] = max(worst[2], math.degrees(2.0 * math.acos(min(1.0, dq))))
    return worst


def test_estimate_tracks_the_truth_in_a_noisy_windy_hover(default_vehicle):
    sim = _hover(default_vehicle, 2, SIM_WIND_SPD=5.0, SIM_WIND_TURB=1.0, **NOISY)
    sim.run_for(5.0)
    horiz, vert, att = _errors(sim, 20.0)
    assert horiz < 1.0 and vert < 0.5 and att < 2.0
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 2.0


def test_estimate_stays_close_through_a_launch(default_vehicle):
    sim = _hover(default_vehicle, 3, **NOISY)
    sim.run_for(5.0)
    assert sim.launch(60.0).accepted
    horiz, vert, att = _errors(sim, 10.0)
    # The recoil is a 4 m/s kick in 10 ms: the accelerometer sees it, so the estimate keeps up.
    assert horiz < 1.5 and vert < 1.0 and att < 4.0
    assert sim.launch_monitor.report.recovery_time_s is not None


def test_truth_option_flies_on_the_simulators_state(default_vehicle):
    sim = _hover(default_vehicle, 4, AHRS_EKF_TYPE=10, **NOISY)
    sim.run_for(2.0)
    ap = sim.autopilot
    for _ in range(10):  # to the next control tick: the autopilot saw the truth before that step
        before, t = sim.state, sim.t_us
        sim.step(1)
        if ap.now_us == t:
            break
    assert ap.state == before


def test_gps_loss_in_a_position_mode_takes_the_ekf_failsafe(default_vehicle):
    sim = _hover(default_vehicle)
    sim.run_for(2.0)
    sim.drain_events()
    sim.params.set("SIM_GPS1_ENABLE", 0)
    sim.run_for(5.0)
    texts = _texts(sim)
    assert any("EKF failsafe" in t and "LAND" in t for t in texts), texts
    assert sim.autopilot.mode_id is ModeId.LAND
    assert _tilt_deg(sim.state.q_wxyz) < 10.0
    assert sim.state.vel_ned_mps[2] > 0.3  # coming down


def test_ekf_failsafe_action_2_holds_altitude(default_vehicle):
    sim = _hover(default_vehicle, FS_EKF_ACTION=2)
    sim.run_for(2.0)
    sim.params.set("SIM_GPS1_ENABLE", 0)
    sim.run_for(5.0)
    assert sim.autopilot.mode_id is ModeId.ALT_HOLD
    assert sim.state.altitude_m == pytest.approx(50.0, abs=1.5)


# --- faults and crashes --------------------------------------------------------------------------

def test_one_weak_motor_still_holds_position(default_vehicle):
    sim = _hover(default_vehicle, SIM_ENGINE_FAIL=1, SIM_ENGINE_MUL=0.8)
    sim.run_for(20.0)
    assert math.hypot(*sim.state.pos_ned_m[:2]) < 1.0
    assert sim.state.altitude_m == pytest.approx(50.0, abs=1.0)
    assert not sim.crashed


def test_a_dead_motor_is_a_crash_and_the_simulation_carries_on(default_vehicle):
    sim = _hover(default_vehicle, SIM_ENGINE_FAIL=1, SIM_ENGINE_MUL=0.0)
    assert sim.run_until(lambda s: s.crashed, 20.0)
    assert not sim.autopilot.armed
    texts = _texts(sim)
    assert any(t.startswith("Crash:") for t in texts) and "Crash: Disarming" in texts
    assert sim.state.landed
    # Still a working simulation: reset and fly again.
    sim.params.set("SIM_ENGINE_FAIL", 0)
    sim.reset("hover50")
    assert not sim.crashed
    sim.run_for(3.0)
    assert sim.state.altitude_m == pytest.approx(50.0, abs=1.0)


def test_a_shove_and_a_twist_push_the_vehicle(default_vehicle):
    sim = _hover(default_vehicle, AHRS_EKF_TYPE=10)
    sim.run_for(1.0)
    sim.params.set("SIM_SHOVE_X", 10.0)
    sim.params.set("SIM_SHOVE_TIME", 200)
    sim.run_for(0.2)
    assert sim.state.vel_ned_mps[0] > 1.0  # 10 m/s² for 0.2 s, less the controller's reaction
    sim.run_for(0.5)
    assert sim.params.get("SIM_SHOVE_TIME") == 0  # back to 0 once done, as ArduPilot
    sim.params.set("SIM_TWIST_Z", 20.0)
    sim.params.set("SIM_TWIST_TIME", 200)
    sim.run_for(0.2)
    assert sim.state.omega_frd_radps[2] > 1.0


def test_the_rocket_drifts_with_the_wind_only_through_its_drag():
    from sitl.physics.rocket_ballistic import RocketState, rocket_step

    def fly(drag_area, wind):
        r = RocketState((0.0, 0.0, -50.0), (60.0, 0.0, 0.0))
        while r.in_flight:
            r = rocket_step(r, 0.01, 1.0, drag_area, 1.204, 9.81, wind)
        return r.pos_ned_m

    calm, windy = fly(0.00098, (0.0, 0.0, 0.0)), fly(0.00098, (0.0, 8.0, 0.0))  # wind towards the east
    assert calm[1] == pytest.approx(0.0, abs=1e-9) and windy[1] > 0.3
    # Without drag the air does nothing: 60 m/s for √(2·50/9.81) s.
    assert fly(0.0, (0.0, 8.0, 0.0)) == pytest.approx((60.0 * math.sqrt(100 / 9.81), 0.0, 0.0), abs=0.01)
