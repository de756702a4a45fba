"""The step kernel: compiled and interpreted engines agree with the reference model."""

from __future__ import annotations

import math
import shutil
import sysconfig
from dataclasses import replace

import pytest

from sitl.core.engines import wants_compiled
from sitl.core.frames import quat_from_euler
from sitl.physics import kernel
from sitl.physics.integrators import renormalize_quaternion
from sitl.physics.integrators import rk4_step as generic_rk4
from sitl.physics.model import QuadModel
from sitl.physics.vehicle_params import AeroParams
from sitl.physics.rigid_body import derivative
from sitl.physics.rotors import motor_lag

X0 = (1.0, -2.0, -30.0, 3.0, -1.0, 0.5, *quat_from_euler(0.3, -0.2, 1.1), 0.7, -0.4, 0.3)
W0 = (380.0, 410.0, 395.0, 420.0)
CMD = (450.0, 300.0, 500.0, 350.0)
WIND = (2.0, -1.0, 0.3)
EXT = (-2.0, 0.5, 1.0, 0.1, -0.2, 0.05, *WIND)  # a wrench, then the wind


def _reference(model, dt):
    """The same step from the readable modules (rigid_body, rotors, integrators)."""
    r = model.rotors
    half = math.exp(-0.5 * dt / r.time_constant_s)
    ws = (W0, motor_lag(W0, CMD, half), motor_lag(W0, CMD, half * half))

    def wrench(w):
        f, t = r.wrench(w)
        return (((f[0] + EXT[0], f[1] + EXT[1], f[2] + EXT[2]), (t[0] + EXT[3], t[1] + EXT[4], t[2] + EXT[5])),
                r.speed_sums(w))

    def deriv(x, u, body):
        return derivative(x, u[0], body, WIND, u[1])

    x = generic_rk4(deriv, X0, dt, wrench(ws[0]), wrench(ws[1]), wrench(ws[2]), model.body)
    renormalize_quaternion(x)
    return (*x, *ws[2])


def _model(vehicle, drag):
    if drag:
        vehicle = replace(vehicle, aero=AeroParams((0.3, 0.3, 0.5), (0.05, 0.05, 0.1), (0.0, 0.0, 0.0), 4.6e-4, 9e-4))
    else:
        vehicle = replace(vehicle, aero=AeroParams())
    return QuadModel.create(vehicle, True)


@pytest.mark.parametrize("drag", [False, True])
def test_engines_agree_with_the_reference(default_vehicle, drag):
    model = _model(default_vehicle, drag)
    ref = _reference(model, 0.001)
    fast = kernel.rk4_step(X0, W0, CMD, EXT, 0.001, model.constants)
    slow = kernel.py_rk4_step(X0, W0, CMD, EXT, 0.001, model.constants)
    assert slow == pytest.approx(ref, rel=1e-13, abs=1e-13)
    assert fast == pytest.approx(ref, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("drag", [False, True])
def test_specific_force_is_the_readable_models(default_vehicle, drag):
    from sitl.physics.rigid_body import aero_wrench
    model = _model(default_vehicle, drag)
    r = model.rotors
    f, _ = r.wrench(W0)
    d = aero_wrench(X0, model.body.aero, WIND, r.speed_sums(W0))[0] if drag else (0.0, 0.0, 0.0)
    m = model.mass.mass_kg
    expected = tuple((f[i] + EXT[i] + d[i]) / m for i in range(3))
    assert kernel.py_specific_force(X0, W0, EXT, model.constants) == pytest.approx(expected, rel=1e-13)
    assert kernel.specific_force(X0, W0, EXT, model.constants) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("drag", [False, True])
def test_engines_agree_over_three_seconds_of_tumbling_flight(default_vehicle, drag):
    """3000 steps of a tumbling, translating body under changing rotor commands: both engines
    stay together (a sign or index slip in either one would make them part within a few steps)."""
    model = _model(default_vehicle, drag)
    xa, xb = X0, X0
    wa, wb = W0, W0
    for i in range(3000):
        cmd = tuple(c * (1.0 + 0.3 * math.sin(0.01 * i + k)) for k, c in enumerate(CMD))
        ya = kernel.rk4_step(xa, wa, cmd, EXT, 0.001, model.constants)
        yb = kernel.py_rk4_step(xb, wb, cmd, EXT, 0.001, model.constants)
        xa, wa, xb, wb = ya[:13], ya[13:], yb[:13], yb[13:]
    assert math.dist(xa[:3], X0[:3]) > 10.0 and max(abs(w) for w in xa[10:13]) > 0.5  # it really moved
    assert xa == pytest.approx(xb, rel=1e-9, abs=1e-9)


def test_the_compiled_kernel_is_in_use_where_it_can_be_built():
    """With a C compiler at install time the extension is built, and it is the engine that runs."""
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if not wants_compiled("KERNEL"):
        assert kernel.ENGINE == "python"
    elif shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc}) here: the interpreted kernel is expected")
    else:
        assert kernel.ENGINE == "c", "a compiler exists but the C kernel was not built or not imported"
        assert kernel.rk4_step is not kernel.py_rk4_step


def test_compiled_kernel_rejects_malformed_input():
    if kernel.ENGINE != "c":
        pytest.skip("the C kernel is not built here")
    with pytest.raises(ValueError, match="expected 13 values"):
        kernel.rk4_step((0.0,) * 12, W0, CMD, EXT, 0.001, (1.0,) * kernel.N_CONSTANTS)


@pytest.mark.parametrize("engine", ["c", "python"])
def test_many_steps_in_one_call_are_the_single_steps(default_vehicle, engine):
    model = _model(default_vehicle, True)
    steps = kernel.rk4_steps if engine == "c" else kernel.py_rk4_steps
    one = kernel.rk4_step if engine == "c" else kernel.py_rk4_step
    y = (*X0, *W0)
    for _ in range(7):
        y = one(y[:13], y[13:], CMD, EXT, 0.001, model.constants)
    got, k = steps(X0, W0, CMD, EXT, 0.001, model.constants, 7)
    assert k == 7 and got == y    # the same floats, bit for bit
    # It stops on the step that reaches the ground: falling from 0.5 m at 10 m/s takes 50 steps.
    low = (0.0, 0.0, -0.5, 0.0, 0.0, 10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    got, k = steps(low, (0.0,) * 4, (0.0,) * 4, (0.0,) * 9, 0.001, model.constants, 1000)
    assert 45 <= k <= 52 and got[2] >= 0.0


@pytest.mark.parametrize("profile", [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1, 0.0, 0.0),        # calm
    ((1.0, -0.5, 0.0), (-6.0, 3.0, 0.2), 0, 60.0, 0.0),     # a square-law profile: stronger with height
    ((0.0, 0.0, 0.0), (4.0, 4.0, 0.0), 2, 30.0, 0.01),      # linear
])
@pytest.mark.parametrize("drag_area_m2", [0.0, 0.004])
def test_the_compiled_rocket_coast_is_the_step_by_step_flight(profile, drag_area_m2):
    """rocket_coast in C against py_coast (rocket_step after rocket_step): the same floats, to the impact."""
    from sitl.physics import rocket_ballistic as rocket

    if rocket.coast is rocket.py_coast:
        pytest.skip("the compiled kernel is not built")
    start = rocket.RocketState((0.0, 0.0, -50.0), (40.0, 10.0, -70.0))
    ref, n_ref = rocket.py_coast(start, 0.02, 100_000, 1.0, drag_area_m2, 1.225, 9.80665, profile)
    got, n_got = rocket.coast(start, 0.02, 100_000, 1.0, drag_area_m2, 1.225, 9.80665, profile)
    assert not ref.in_flight and ref.pos_ned_m[2] == 0.0 and n_ref > 100
    assert (got, n_got) == (ref, n_ref)
    # Cut short, it stops in the air where the loop does.
    assert rocket.coast(start, 0.02, 50, 1.0, drag_area_m2, 1.225, 9.80665, profile) == \
        rocket.py_coast(start, 0.02, 50, 1.0, drag_area_m2, 1.225, 9.80665, profile)
