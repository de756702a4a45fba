"""The step kernel: compiled and interpreted engines agree with the reference model."""

from __future__ import annotations

import math

import pytest

from sitl.core.frames import quat_from_euler
from sitl.physics import kernel
from sitl.physics.model import QuadModel
from sitl.physics.rigid_body import derivative
from sitl.physics.integrators import rk4_step as generic_rk4, renormalize_quaternion
from sitl.physics.rotors import motor_lag

X0 = (1.0, -2.0, -30.0, 3.0, -1.0, 0.5, *quat_from_euler(0.3, -0.2, 1.1), 0.7, -0.4, 0.3)
W0 = (380.0, 410.0, 395.0, 420.0)
CMD = (450.0, 300.0, 500.0, 350.0)
EXT = (-2.0, 0.5, 1.0, 0.1, -0.2, 0.05)


def _reference(model, dt):
    """The same step from the readable modules (rigid_body, rotors, integrators)."""
    r = model.rotors
    half = math.exp(-0.5 * dt / r.time_constant_s)
    ws = (W0, motor_lag(W0, CMD, half), motor_lag(W0, CMD, half * half))

    def wrench(w):
        f, t = r.wrench(w)
        return ((f[0] + EXT[0], f[1] + EXT[1], f[2] + EXT[2]), (t[0] + EXT[3], t[1] + EXT[4], t[2] + EXT[5]))

    x = generic_rk4(derivative, X0, dt, wrench(ws[0]), wrench(ws[1]), wrench(ws[2]), model.body)
    renormalize_quaternion(x)
    return (*x, *ws[2])


@pytest.mark.parametrize("drag", [False, True])
def test_engines_agree_with_the_reference(default_vehicle, drag):
    from dataclasses import replace
    from sitl.physics.params import AeroParams
    vehicle = default_vehicle
    if drag:
        vehicle = replace(vehicle, aero=AeroParams((0.3, 0.3, 0.5), (0.05, 0.05, 0.1), (2.0, -1.0, 0.0)))
    model = QuadModel.create(vehicle, True)
    ref = _reference(model, 0.001)
    fast = kernel.rk4_step(X0, W0, CMD, EXT, 0.001, model.constants)
    slow = kernel.py_rk4_step(X0, W0, CMD, EXT, 0.001, model.constants)
    assert slow == pytest.approx(ref, rel=1e-13, abs=1e-13)
    assert fast == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_engine_is_reported():
    assert kernel.ENGINE in ("c", "python")


def test_compiled_kernel_rejects_malformed_input():
    if kernel.ENGINE != "c":
        pytest.skip("the C kernel is not built here")
    with pytest.raises(ValueError, match="expected 13 values"):
        kernel.rk4_step((0.0,) * 12, W0, CMD, EXT, 0.001, (1.0,) * 45)
