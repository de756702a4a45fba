"""The vehicle file's schema: every key, its type, unit (in its name) and range.

A schema is a tree of :class:`Section` and :class:`Field`.  Validation walks the
parsed YAML against it and collects *every* problem with its dotted key path,
so one run tells a user all that is wrong with a file.  Nothing is silently
defaulted: a physical quantity without a default here must be in the file
(directly or through ``base:``).
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any, Mapping, Union

from sitl.physics import recoil

_MISSING = object()


@dataclass(frozen=True)
class Field:
    """A leaf value.

    ``kind`` is one of ``float``, ``int``, ``str``, ``bool``, ``vec3`` (three
    floats), ``table`` (a list of ``[x, y]`` pairs, x strictly increasing) or
    ``params`` (a mapping of autopilot parameter name → number).
    ``gt``/``ge``/``le``/``lt`` bound numbers (each element of a ``vec3``; the
    ``y`` of a ``table``, whose ``x`` must be at least 0).
    """

    kind: str
    default: Any = _MISSING
    gt: float | None = None
    ge: float | None = None
    le: float | None = None
    lt: float | None = None
    choices: tuple[Any, ...] | None = None
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is _MISSING


@dataclass(frozen=True)
class Section:
    """A mapping of named children; unknown keys are errors."""

    children: Mapping[str, Union["Section", Field]]
    required: bool = True
    doc: str = ""


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_number(path: str, v: Any, f: Field, errors: list[str]) -> float | None:
    if not _is_number(v):
        errors.append(f"{path}: expected a number, got {v!r}")
        return None
    x = float(v)
    if not math.isfinite(x):
        errors.append(f"{path}: must be finite, got {v!r}")
        return None
    for bound, ok, word in ((f.gt, lambda b: x > b, ">"), (f.ge, lambda b: x >= b, ">="),
                            (f.le, lambda b: x <= b, "<="), (f.lt, lambda b: x < b, "<")):
        if bound is not None and not ok(bound):
            errors.append(f"{path}: must be {word} {bound:g}, got {x:g}")
            return None
    return x


def _validate_field(path: str, v: Any, f: Field, errors: list[str]) -> Any:
    if f.kind == "float":
        return _check_number(path, v, f, errors)
    if f.kind == "int":
        if not isinstance(v, int) or isinstance(v, bool):
            errors.append(f"{path}: expected an integer, got {v!r}")
            return None
        x = _check_number(path, v, f, errors)
        if f.choices is not None and v not in f.choices:
            errors.append(f"{path}: must be one of {list(f.choices)}, got {v!r}")
            return None
        return None if x is None else int(v)
    if f.kind == "str":
        if not isinstance(v, str):
            errors.append(f"{path}: expected a string, got {v!r}")
            return None
        if f.choices is not None and v not in f.choices:
            errors.append(f"{path}: must be one of {list(f.choices)}, got {v!r}")
            return None
        return v
    if f.kind == "bool":
        if not isinstance(v, bool):
            errors.append(f"{path}: expected true or false, got {v!r}")
            return None
        return v
    if f.kind == "vec3":
        if not isinstance(v, (list, tuple)) or len(v) != 3:
            errors.append(f"{path}: expected a list of three numbers, got {v!r}")
            return None
        out = [_check_number(f"{path}[{i}]", e, f, errors) for i, e in enumerate(v)]
        return None if any(e is None for e in out) else tuple(out)
    if f.kind == "table":
        if not isinstance(v, (list, tuple)):
            errors.append(f"{path}: expected a list of [x, y] pairs, got {v!r}")
            return None
        rows: list[tuple[float, float]] = []
        for i, row in enumerate(v):
            if not isinstance(row, (list, tuple)) or len(row) != 2:
                errors.append(f"{path}[{i}]: expected a pair [x, y], got {row!r}")
                return None
            x = _check_number(f"{path}[{i}][0]", row[0], Field("float", ge=0.0), errors)
            y = _check_number(f"{path}[{i}][1]", row[1], f, errors)
            if x is None or y is None:
                return None
            if rows and x <= rows[-1][0]:
                errors.append(f"{path}[{i}]: x must increase ({x:g} after {rows[-1][0]:g})")
                return None
            rows.append((x, y))
        return tuple(rows)
    if f.kind == "params":
        if not isinstance(v, Mapping):
            errors.append(f"{path}: expected a mapping of parameter names to numbers, got {v!r}")
            return None
        params: dict[str, float] = {}
        for name, value in v.items():
            if not isinstance(name, str):
                errors.append(f"{path}: parameter name {name!r} is not a string")
                continue
            x = _check_number(f"{path}.{name}", value, Field("float"), errors)
            if x is not None:
                params[name] = x
        return params
    raise AssertionError(f"unknown field kind {f.kind}")


def validate(data: Any, schema: Section, path: str = "") -> tuple[dict[str, Any], list[str]]:
    """Check ``data`` against ``schema``; return (values with defaults filled, problems)."""
    errors: list[str] = []
    out = _validate_section(data, schema, path, errors)
    return out, errors


def _validate_section(data: Any, schema: Section, path: str, errors: list[str]) -> dict[str, Any]:
    where = path or "(top level)"
    if not isinstance(data, Mapping):
        errors.append(f"{where}: expected a mapping, got {data!r}")
        return {}
    out: dict[str, Any] = {}
    for key in data:
        if key not in schema.children:
            near = difflib.get_close_matches(str(key), list(schema.children), n=1)
            hint = f" (did you mean '{near[0]}'?)" if near else ""
            errors.append(f"{path + '.' if path else ''}{key}: unknown key{hint}")
    for key, child in schema.children.items():
        sub = f"{path}.{key}" if path else key
        if key not in data:
            if isinstance(child, Section):
                if child.required:
                    # Report the missing leaves one by one, so the message names them.
                    out[key] = _validate_section({}, child, sub, errors)
            elif child.required:
                errors.append(f"{sub}: missing (required{', ' + child.doc if child.doc else ''})")
            else:
                out[key] = child.default
            continue
        if isinstance(child, Section):
            out[key] = _validate_section(data[key], child, sub, errors)
        else:
            out[key] = _validate_field(sub, data[key], child, errors)
    return out


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``override`` laid over it, mappings merged key by key."""
    out = dict(base)
    for k, v in override.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = v
    return out



POSITIVE: dict[str, Any] = {"gt": 0.0}

VEHICLE_SCHEMA = Section({
    "schema_version": Field("int", choices=(1,), doc="always 1"),
    "name": Field("str"),
    "description": Field("str", default=""),
    "base": Field("str", default=""),
    "quadcopter": Section({
        "mass_kg": Field("float", **POSITIVE),
        "inertia_kgm2": Section({
            "xx": Field("float", **POSITIVE), "yy": Field("float", **POSITIVE),
            "zz": Field("float", **POSITIVE),
            "xy": Field("float", default=0.0), "xz": Field("float", default=0.0),
            "yz": Field("float", default=0.0),
        }),
        "arm_length_m": Field("float", **POSITIVE),
        "crash_speed_mps": Field("float", **POSITIVE),
    }),
    "rotor": Section({
        "thrust_coeff_n_per_radps2": Field("float", **POSITIVE),
        "torque_coeff_nm_per_radps2": Field("float", **POSITIVE),
        "time_constant_s": Field("float", gt=0.0, le=1.0),
        "max_speed_radps": Field("float", **POSITIVE),
    }),
    "rocket": Section({
        "mass_kg": Field("float", **POSITIVE),
        "length_m": Field("float", ge=0.0),
        "drag_area_m2": Field("float", ge=0.0),
        "diameter_m": Field("float", default=0.0, ge=0.0, le=2.0,
                            doc="with drag_coefficient (and/or cd_mach): sets drag_area_m2 = C_d·π d²/4"),
        "drag_coefficient": Field("float", default=0.0, ge=0.0, le=5.0),
        "cd_mach": Field("table", default=(), ge=0.0, le=5.0,
                         doc="C_d against Mach on the diameter's area, [[mach, cd], ...] (sets drag_area_mach_m2)"),
        "drag_area_mach_m2": Field("table", default=(), ge=0.0,
                                   doc="C_d·A (m²) against Mach, [[mach, cda], ...], interpolated, for the "
                                       "powered flight of a rocket with a motor (empty: drag_area_m2 at all speeds)"),
        "motor": Field("str", default="", doc="a RASP .eng file (shipped name or path); empty: no motor"),
        "synthetic_motor": Section({
            "designation": Field("str", doc="a name for it (reports say it is synthetic)"),
            "total_impulse_ns": Field("float", gt=0.0, le=1e6),
            "burn_time_s": Field("float", gt=0.0, le=100.0),
            "propellant_kg": Field("float", gt=0.0),
            "total_kg": Field("float", gt=0.0),
            "shape": Field("str", default="flat", choices=("flat", "progressive", "regressive")),
        }, required=False, doc="a motor with no published curve, from its impulse, burn time and shape "
                               "(instead of rocket.motor)"),
    }),
    "launcher": Section({
        "mount_frd_m": Field("vec3", ge=-5.0, le=5.0),
        "elevation_deg": Field("float", ge=-90.0, le=90.0),
        "default_velocity_mps": Field("float", default=60.0, ge=1.0, le=500.0,
                                      doc="velocity of a launch fired from a servo output or relay"),
        "tube": Section({
            "length_m": Field("float", gt=0.0, le=5.0),
            "friction": Field("float", ge=0.0, le=2.0),
            "plume_fraction": Field("float", ge=0.0, le=1.0),
        }, required=False, doc="the launch tube the 'tube' recoil model fires the motor in"),
        "recoil": Section({
            "model": Field("str", choices=recoil.names()),
            "recoil_fraction": Field("float", gt=0.0, le=1.0),
            "pulse_duration_s": Field("float", ge=0.0, le=5.0),
            "thesis_window_s": Field("float", ge=0.0, le=600.0),
        }),
    }),
    "battery": Section({
        "cells": Field("int", ge=1, le=24),
        "capacity_mah": Field("float", **POSITIVE),
        "internal_resistance_ohm": Field("float", **POSITIVE),
        "power_efficiency": Field("float", gt=0.0, le=1.0),
        "avionics_current_a": Field("float", ge=0.0),
    }),
    "environment": Section({
        "gravity_mps2": Field("float", **POSITIVE),
        "air_density_kgm3": Field("float", **POSITIVE),
        "wind_ned_mps": Field("vec3", default=(0.0, 0.0, 0.0), ge=-100.0, le=100.0),
    }),
    "aero": Section({
        "linear_drag_frd_n_per_mps": Field("vec3", default=(0.0, 0.0, 0.0), ge=0.0),
        "quadratic_drag_frd_n_per_mps2": Field("vec3", default=(0.0, 0.0, 0.0), ge=0.0),
        "rotor_drag_xy_n_per_radps_mps": Field("float", default=0.0, ge=0.0, le=0.1),
        "rotor_drag_z_n_per_radps_mps": Field("float", default=0.0, ge=0.0, le=0.1),
    }, required=False),
    # None (no overrides) rather than {}: a shared mutable default is a trap.
    "params": Field("params", default=None, doc="autopilot parameter overrides"),
})
