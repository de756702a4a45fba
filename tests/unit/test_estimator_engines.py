"""The estimator's prediction: the Python reference and its C twin agree, and it integrates correctly."""

from __future__ import annotations

import math
import shutil
import sysconfig

import pytest

from sitl.core.engines import wants_compiled
from sitl.autopilot import estimator_kernel
from sitl.core.frames import body_to_ned, quat_from_euler

needs_c = pytest.mark.skipif(estimator_kernel.ENGINE != "c", reason="the compiled prediction is not built here")
G = 9.80665
K = (0.3, -0.2, -G + 0.1, G, 0.1, 0.05, 0.002, 0.3, 0.05)


def _x(a):
    q = quat_from_euler(0.4 * math.sin(a), 0.3 * math.cos(1.7 * a), 3.0 * math.sin(0.3 * a))
    return [*q, 10 * math.sin(a), -5.0, -50.0 + math.cos(a), 1.0, -2.0 * math.cos(a), 0.3, 0.01, -0.02, 0.005, 0.05]


def _imu(a):
    return (0.5 * math.sin(2 * a), -0.4 * math.cos(a), -G + math.sin(3 * a), 0.8 * math.sin(a), -0.6, 0.3 * math.cos(a),
            0.2 * math.cos(a), 0.05 * math.sin(a), 0.45)


@needs_c
def test_the_engines_agree_tick_by_tick():
    """Inputs sweep through attitudes, the trusted and untrusted accelerometer, the compass wrap."""
    for i in range(3000):
        a = 0.01 * i
        x, imu = _x(a), _imu(a)
        k = K if i % 3 else (*K[:7], 0.01, K[8])  # sometimes the accelerometer is not trusted
        assert estimator_kernel.predict_fn(x, imu, k, 0.0025) == pytest.approx(
            estimator_kernel.py_predict(x, imu, k, 0.0025), rel=1e-12, abs=1e-14), i


def test_a_level_hover_with_exact_sensors_stays_put():
    """At rest, level, reading exactly -g and the earth's field: nothing moves, no bias is learnt."""
    from sitl.autopilot.estimator import MAG_HEADING_RAD
    from sitl.physics.sensors import MAG_NED_GAUSS
    x = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, -50.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    k = (0.0, 0.0, -G, G, 0.1, 0.05, 0.002, 0.3, MAG_HEADING_RAD)
    for fn in (estimator_kernel.py_predict, estimator_kernel.predict_fn):
        out = fn(x, (0.0, 0.0, -G, 0.0, 0.0, 0.0, *MAG_NED_GAUSS), k, 0.0025)
        assert out[:14] == pytest.approx(x, abs=1e-12)


def test_a_constant_rate_and_acceleration_are_integrated_exactly():
    """No corrections (gains 0): a body rate turns the attitude by rate × dt exactly, and a constant
    specific force moves the position by ½ a dt² on top of v dt."""
    q0 = quat_from_euler(0.2, -0.1, 0.5)
    x = [*q0, 1.0, 2.0, -30.0, 3.0, -1.0, 0.5, 0.0, 0.0, 0.0, 0.0]
    f = (1.0, -0.5, -G)
    k = (0.0, 0.0, -G, G, 0.0, 0.0, 0.0, 0.3, 0.0)
    dt = 0.0025
    out = estimator_kernel.py_predict(x, (*f, 0.0, 0.0, 0.7, 0.0, 0.0, 0.0), k, dt)
    a = body_to_ned(q0, f)
    a = (a[0], a[1], a[2] + G)
    for i in range(3):
        assert out[4 + i] == pytest.approx(x[4 + i] + x[7 + i] * dt + 0.5 * a[i] * dt * dt, abs=1e-12)
        assert out[7 + i] == pytest.approx(x[7 + i] + a[i] * dt, abs=1e-12)
    yaw = math.atan2(2 * (out[0] * out[3] + out[1] * out[2]), 1 - 2 * (out[2] ** 2 + out[3] ** 2))
    # A body yaw rate about a tilted z axis: the heading change is close to (not exactly) rate × dt.
    assert yaw - 0.5 == pytest.approx(0.7 * dt, rel=0.05)


def test_the_compiled_prediction_is_in_use_where_it_can_be_built():
    """Where a compiler exists at install time the extension must be built (a silent fallback would
    cost the loop its speed)."""
    if not wants_compiled("ESTIMATOR"):
        pytest.skip("SITL_ESTIMATOR=python forces the interpreted prediction")
    if shutil.which(sysconfig.get_config_var("CC").split()[0] if sysconfig.get_config_var("CC") else "cc") is None:
        pytest.skip("no C compiler here")
    assert estimator_kernel.ENGINE == "c"


@needs_c
def test_compiled_prediction_rejects_malformed_input():
    with pytest.raises(ValueError, match="x: expected 14"):
        estimator_kernel.predict_fn([0.0] * 13, _imu(0.0), K, 0.0025)
    with pytest.raises(TypeError):
        estimator_kernel.predict_fn(_x(0.0), ["a"] * 9, K, 0.0025)
