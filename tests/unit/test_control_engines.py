"""The control cascade's two engines, the Python reference and its C twin, fly the same."""

from __future__ import annotations

import math
import shutil
import sysconfig

import pytest

from sitl.core.engines import wants_compiled
from sitl.autopilot.autopilot import ALL_PARAMS
from sitl.autopilot.control import compiled_cascade as engine
from sitl.autopilot.control.cascade import ControlCascade
from sitl.autopilot.control.control_model import ControlModel
from sitl.autopilot.control.position import ANGLE, POS, RATE, THRUST, VEL, NavTarget
from sitl.core.frames import quat_from_euler
from sitl.core.params import ParamStore
from sitl.runtime.simulation import Simulation

needs_c = pytest.mark.skipif(engine.step is None, reason="the compiled cascade is not built here")

TARGETS = [
    NavTarget(POS, POS, (30.0, -20.0, -60.0), (1.0, 0.5, -0.2), yaw_rad=1.0),  # far: sqrt controller, tilt limit
    NavTarget(VEL, VEL, vel_ned_mps=(8.0, -3.0, 1.0), yaw_rad=-2.0, speed_h_mps=5.0),
    NavTarget(ANGLE, THRUST, roll_pitch_rad=(0.3, -0.2), thrust_fraction=1.4, yaw_rad=0.5, yaw_rate_radps=0.4),
    NavTarget(ANGLE, POS, pos_ned_m=(0.0, 0.0, -55.0), roll_pitch_rad=(-0.1, 0.4), yaw_rad=3.0),
    NavTarget(POS, RATE, (1.0, 1.0, -50.0), (0.0, 0.0, 1.2), yaw_rad=0.0, speed_dn_mps=2.0),
]


@needs_c
def test_both_engines_give_the_same_throttles_over_a_long_run(default_vehicle):
    """Each target for 2000 ticks from a tumbling state, saturating the mixer at times: any slip in the
    translation (an index, a sign, a freeze flag) would part the two within a few ticks."""
    py = ControlCascade(ParamStore(ALL_PARAMS), use_c=False)
    c = ControlCascade(ParamStore(ALL_PARAMS), use_c=True)
    model = ControlModel.from_vehicle(default_vehicle, True)
    saturated_seen = False
    for k, t in enumerate(TARGETS):
        for i in range(2000):
            a = 0.001 * i + k
            q = quat_from_euler(0.6 * math.sin(a), 0.5 * math.cos(1.3 * a), 2.0 * math.sin(0.2 * a))
            args = ((5 * math.sin(a), 3 * math.cos(a), -50 + math.sin(2 * a)), (2 * math.cos(a), -math.sin(a), 0.5),
                    q, (2 * math.sin(3 * a), -1.5 * math.cos(2 * a), 0.8 * math.sin(a)), model, 0.0025)
            out_py, out_c = py.update(t, *args), c.update(t, *args)
            # Float for float: no fused multiply-adds in the build, no hypot on either side.
            assert out_c == out_py, (k, i)
            assert c.saturated == py.saturated and c.last_collective_n == py.last_collective_n
            assert c.desired_q_wxyz == py.desired_q_wxyz
            saturated_seen |= py.saturated
    assert saturated_seen


@needs_c
def test_the_mixers_yaw_bisection_count_comes_from_python(default_vehicle, monkeypatch):
    """The saturated mixer's bisection count is Python's constant, passed in the gains: changed, the
    throttles change, and the two engines still agree."""
    from sitl.autopilot.control import attitude, cascade
    model = ControlModel.from_vehicle(default_vehicle, True)
    runs = {}
    for n in (12, 2):
        monkeypatch.setattr(attitude, "MIX_YAW_BISECTIONS", n)
        monkeypatch.setattr(cascade, "MIX_YAW_BISECTIONS", n)
        py, c = ControlCascade(ParamStore(ALL_PARAMS), use_c=False), ControlCascade(ParamStore(ALL_PARAMS), use_c=True)
        outs = []
        for k, t in enumerate(TARGETS):
            for i in range(400):
                a = 0.001 * i + k
                q = quat_from_euler(0.6 * math.sin(a), 0.5 * math.cos(1.3 * a), 2.0 * math.sin(0.2 * a))
                args = ((5 * math.sin(a), 3 * math.cos(a), -50 + math.sin(2 * a)),
                        (2 * math.cos(a), -math.sin(a), 0.5), q,
                        (2 * math.sin(3 * a), -1.5 * math.cos(2 * a), 0.8 * math.sin(a)), model, 0.0025)
                out_py, out_c = py.update(t, *args), c.update(t, *args)
                assert out_c == out_py, (n, k, i)
                outs.append(out_py)
        runs[n] = outs
    assert runs[2] != runs[12]


@needs_c
def test_both_engines_fly_the_same_launch(default_vehicle, monkeypatch):
    runs = []
    for use_c in (False, True):
        monkeypatch.setattr(engine, "step", engine.step if use_c else None)
        sim = Simulation(default_vehicle, scenario="hover50")
        sim.run_for(1.0)
        sim.launch(60.0)
        sim.run_for(3.0)
        runs.append(sim.state)
    assert runs[1].pos_ned_m == pytest.approx(runs[0].pos_ned_m, abs=1e-9)
    assert runs[1].q_wxyz == pytest.approx(runs[0].q_wxyz, abs=1e-9)


def test_the_compiled_cascade_is_in_use_where_it_can_be_built():
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if not wants_compiled("CONTROL"):
        assert engine.ENGINE == "python"
    elif shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc}) here")
    else:
        assert engine.ENGINE == "c" and engine.step is not None


def test_the_compiled_quiet_loop_is_in_use_where_it_can_be_built():
    """tests/unit/test_quiet.py skips without the C loop: where a compiler exists it must be there, so
    that a stale or missing build fails here instead of leaving the suite green."""
    from sitl.runtime import quiet
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if not wants_compiled("QUIET"):
        assert quiet.ENGINE != "c"
    elif shutil.which(cc) is None:
        pytest.skip(f"no C compiler ({cc}) here")
    else:
        assert quiet.ENGINE == "c"


def test_the_gains_layout_is_one_list_by_name():
    # The C module publishes its layout (CASCADE_GAINS); the packer fills the tuple by name.
    assert len(engine.GAIN_NAMES) == engine.N_GAINS == 43 and len(set(engine.GAIN_NAMES)) == 43
    if engine.ENGINE == "c":
        from sitl.autopilot.control import _cascade
        assert _cascade.GAIN_NAMES == engine.GAIN_NAMES
    values = dict.fromkeys(engine.GAIN_NAMES, 1.0)
    assert engine.pack_gains(values) == (1.0,) * 43
    del values["min_tilt_cos"]
    with pytest.raises(KeyError, match="min_tilt_cos"):
        engine.pack_gains(values)
    with pytest.raises(KeyError, match="rate_yaw_imax"):
        engine.pack_gains(dict(dict.fromkeys(engine.GAIN_NAMES, 1.0), rate_yaw_imax=0.5))
