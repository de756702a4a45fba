"""The parameter registry (several owners, one set) and the recoil model registry."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sitl.autopilot.launch_sequence import launch_overrides
from sitl.config.schema import VEHICLE_SCHEMA
from sitl.core.params import ParamDef, ParamRegistry, ParamStore
from sitl.errors import ParamError
from sitl.physics import recoil
from sitl.runtime.simulation import Simulation

MANUAL = Path(__file__).resolve().parents[2] / "docs" / "architecture.md"


def _registry():
    a = ParamStore([ParamDef("A_ONE", 1, 0, 10, "cm", "one"), ParamDef("A_TWO", 2, 0, 10, "", "two")])
    b = ParamStore([ParamDef("B_ONE", 5, 0, 10, "deg", "three")])
    return a, b, ParamRegistry([("a", a), ("b", b)])


def test_owners_are_one_set_in_a_fixed_order():
    a, b, reg = _registry()
    assert reg.names == ("A_ONE", "A_TWO", "B_ONE") and len(reg) == 3 and reg.owners == ("a", "b")
    assert reg.index("B_ONE") == 2 and reg.owner("B_ONE") == "b" and reg.get_si("A_ONE") == 0.01


def test_a_write_goes_through_its_owner_and_its_hooks():
    a, b, reg = _registry()
    seen = []
    b.on_change(lambda n, v: seen.append((n, v)))
    reg.set("B_ONE", 7)
    assert b.get("B_ONE") == 7 and seen == [("B_ONE", 7.0)]
    with pytest.raises(ParamError, match="outside"):
        reg.set("B_ONE", 11)
    with pytest.raises(ParamError, match="unknown parameter"):
        reg.set("C_ONE", 1)


def test_a_name_may_belong_to_one_owner_only():
    a = ParamStore([ParamDef("X", 1, 0, 10, "", "x")])
    with pytest.raises(ValueError, match="declared by both"):
        ParamRegistry([("a", a), ("b", ParamStore([ParamDef("X", 1, 0, 10, "", "x")]))])


def test_the_simulation_serves_autopilot_and_launcher_parameters(default_vehicle):
    sim = Simulation(default_vehicle)
    assert {"autopilot", "launcher"} <= set(sim.params.owners)
    assert sim.params.owner("WPNAV_SPEED") == "autopilot" and sim.params.owner("LNCH_RECOIL") == "launcher"
    # The launcher's defaults are the vehicle file's.
    assert sim.params.get("LNCH_RECOIL") == recoil.code_of("momentum")
    assert sim.params.get("LNCH_RECOIL_FRAC") == default_vehicle.launcher.recoil_fraction


def test_lnch_recoil_chooses_the_model_of_a_launch_that_names_none(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50")
    sim.params.set("LNCH_RECOIL", recoil.code_of("thesis"))
    sim.run_for(0.5)
    out = sim.launch(60.0)
    assert out.accepted and out.report.model == "thesis"
    sim.reset()
    sim.run_for(0.5)
    assert sim.launch(60.0, model="momentum").report.model == "momentum"  # the command still wins


def test_recoil_models_have_unique_names_and_codes_and_feed_the_schema():
    names = [m.name for m in recoil.MODELS]
    codes = [m.code for m in recoil.MODELS]
    assert len(set(names)) == len(names) and len(set(codes)) == len(codes)
    assert recoil.VEHICLE_DEFAULT_CODE not in codes
    field = VEHICLE_SCHEMA.children["launcher"].children["recoil"].children["model"]
    assert field.choices == recoil.names()
    for m in recoil.MODELS:
        assert recoil.by_code(m.code) is m and recoil.get(m.name) is m and m.summary
        assert callable(m.module.check) and callable(m.module.separate)


@pytest.mark.parametrize("model", recoil.MODELS, ids=lambda m: m.name)
def test_the_launch_command_decodes_every_code(model):
    assert launch_overrides(model.code, 0.0, 0.0, 0.0) == {"model": model.name}


def test_an_unknown_code_is_refused_with_a_reason(default_vehicle):
    sim = Simulation(default_vehicle, scenario="hover50")
    sim.run_for(0.2)
    out = sim.launch(60.0, **launch_overrides(99, 0.0, 0.0, 0.0))
    assert not out.accepted and "unknown recoil model 'code 99'" in out.refusal.reason


def test_the_manual_lists_every_recoil_model_with_its_code():
    text = MANUAL.read_text(encoding="utf-8")
    for m in recoil.MODELS:
        assert re.search(rf"\|\s*`{m.name}`\s*\|\s*{m.code}\s*\|", text), f"{MANUAL.name} has no row for {m.name}"
