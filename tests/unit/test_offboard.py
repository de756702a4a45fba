"""Offboard commands through the cascade's mixer: a zero residual changes nothing, the signs are FRD's."""

from __future__ import annotations

import pytest

from sitl.autopilot.control.cascade import ControlCascade
from sitl.autopilot.control.control_model import ControlModel
from sitl.autopilot.control.offboard import OutputResidual, RateThrust, offboard_throttles
from sitl.autopilot.autopilot import ALL_PARAMS
from sitl.core.params import ParamStore


@pytest.fixture
def parts(default_vehicle):
    return ControlCascade(ParamStore(ALL_PARAMS)), ControlModel.from_vehicle(default_vehicle, True)


def test_a_zero_residual_gives_back_the_cascades_throttles(parts):
    cascade, model = parts
    baseline = (0.61, 0.63, 0.6, 0.64)
    out = offboard_throttles(OutputResidual((0.0, 0.0, 0.0), 0.0), cascade, baseline, (0.0, 0.0, 0.0), model, 0.0025)
    assert out == pytest.approx(baseline, abs=1e-12)


def test_residual_signs_follow_frd(parts):
    cascade, model = parts
    h = model.hover_throttle
    base = (h, h, h, h)
    # Rotor order (sitl.physics.vehicle_params.FrameParams): 0 front right, 1 front left, 2 rear left, 3 rear right.
    roll = offboard_throttles(OutputResidual((0.1, 0.0, 0.0), 0.0), cascade, base, (0.0, 0.0, 0.0), model, 0.0025)
    assert roll[1] > h and roll[2] > h and roll[0] < h and roll[3] < h  # right wing down: the left rotors push
    pitch = offboard_throttles(OutputResidual((0.0, 0.1, 0.0), 0.0), cascade, base, (0.0, 0.0, 0.0), model, 0.0025)
    assert pitch[0] > h and pitch[1] > h and pitch[2] < h and pitch[3] < h  # nose up: the front rotors push
    up = offboard_throttles(OutputResidual((0.0, 0.0, 0.0), 0.2), cascade, base, (0.0, 0.0, 0.0), model, 0.0025)
    # +20 % of the weight shared by four rotors, thrust going with the throttle's square
    assert up[0] == pytest.approx(h * 1.2 ** 0.5, rel=1e-9)


def test_rate_and_thrust_replace_the_loops_above_the_rate_loop(parts):
    cascade, model = parts
    hover_fraction = model.weight_n / (4.0 * model.rotor_max_thrust_n)
    level = offboard_throttles(RateThrust((0.0, 0.0, 0.0), hover_fraction), cascade, None, (0.0, 0.0, 0.0), model, 0.0025)
    assert level == pytest.approx((model.hover_throttle,) * 4, rel=1e-9)
    assert cascade.last_collective_n == pytest.approx(model.weight_n)
    roll = offboard_throttles(RateThrust((1.0, 0.0, 0.0), hover_fraction), cascade, None, (0.0, 0.0, 0.0), model, 0.0025)
    assert roll[1] > roll[0] and roll[2] > roll[3]
