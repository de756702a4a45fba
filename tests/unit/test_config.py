"""Strict vehicle files: every error names the file and the key path."""

from __future__ import annotations

import textwrap

import pytest

from sitl.config import load_vehicle, shipped_vehicles
from sitl.errors import ConfigError


def _write(tmp_path, text, name="v.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_shipped_vehicles_load_with_the_study_values():
    assert {"default", "thesis"} <= set(shipped_vehicles())
    v = load_vehicle("default").vehicle
    assert v.quad_mass_kg == 4.0 and v.rocket.mass_kg == 1.0
    assert v.quad_inertia_kgm2[0][0] == v.quad_inertia_kgm2[2][2] == 0.06
    assert v.gravity_mps2 == 9.81 and v.air_density_kgm3 == 1.204
    tw = 4 * v.rotor.max_thrust_n / ((v.quad_mass_kg + v.rocket.mass_kg) * v.gravity_mps2)
    assert 1.9 < tw < 2.2
    assert v.launcher.recoil_model == "momentum"
    t = load_vehicle("thesis")
    assert t.vehicle.launcher.recoil_model == "thesis" and t.name == "thesis"
    assert t.vehicle.quad_mass_kg == 4.0  # inherited from base: default


def test_unknown_key_is_named_with_a_suggestion(tmp_path):
    p = _write(tmp_path, """
        base: default
        name: typo
        rotor:
          thrust_coef_n_per_radps2: 1.0e-5
        """)
    with pytest.raises(ConfigError) as e:
        load_vehicle(p)
    msg = str(e.value)
    assert str(p) in msg and "rotor.thrust_coef_n_per_radps2: unknown key" in msg
    assert "did you mean 'thrust_coeff_n_per_radps2'" in msg


def test_missing_quantities_are_each_named(tmp_path):
    p = _write(tmp_path, """
        schema_version: 1
        name: bare
        quadcopter: {mass_kg: 4.0}
        """)
    with pytest.raises(ConfigError) as e:
        load_vehicle(p)
    problems = e.value.problems
    assert "quadcopter.arm_length_m: missing (required)" in problems
    assert "rotor.thrust_coeff_n_per_radps2: missing (required)" in problems
    assert "quadcopter.inertia_kgm2.xx: missing (required)" in problems


@pytest.mark.parametrize("override,expected", [
    ("quadcopter: {mass_kg: -4}", "quadcopter.mass_kg: must be > 0, got -4"),
    ("rotor: {time_constant_s: .nan}", "rotor.time_constant_s: must be finite"),
    ("launcher: {recoil: {model: cannon}}", "launcher.recoil.model: must be one of"),
    ("launcher: {mount_frd_m: [0, 0]}", "launcher.mount_frd_m: expected a list of three numbers"),
    ("rotor: {max_speed_radps: 100}", "rotor: full thrust"),
    ("quadcopter: {inertia_kgm2: {xx: 0.06, yy: 0.06, zz: 0.06, xy: 0.2}}",
     "quadcopter.inertia_kgm2: not positive definite"),
    ("params: {WPNAV_SPEED: fast}", "params.WPNAV_SPEED: expected a number"),
])
def test_out_of_range_values_are_named(tmp_path, override, expected):
    p = _write(tmp_path, f"base: default\nname: bad\n{override}\n")
    with pytest.raises(ConfigError) as e:
        load_vehicle(p)
    assert expected in str(e.value) and str(p) in str(e.value)


def test_bad_yaml_and_missing_file_are_config_errors(tmp_path):
    p = _write(tmp_path, "name: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_vehicle(p)
    with pytest.raises(ConfigError, match="no such vehicle file"):
        load_vehicle(tmp_path / "nope.yaml")


def test_base_cycle_is_reported(tmp_path):
    _write(tmp_path, "base: b.yaml\nname: a\n", "a.yaml")
    _write(tmp_path, "base: a.yaml\nname: b\n", "b.yaml")
    with pytest.raises(ConfigError, match="include each other"):
        load_vehicle(tmp_path / "a.yaml")
