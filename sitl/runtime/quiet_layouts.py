"""The quiet loop's constant blocks, by name: what ``_quiet.c`` reads, field by field.

Each block's fields are listed once here and once in ``_quiet_layouts.h`` (X-macros that give C
its indices); :mod:`.quiet` refuses a build whose lists differ, and :func:`pack` fills a block
by name, so a field missing, unknown or out of place is an error instead of a wrong number.
Units are in the names (``_us`` µs, ``_rad``, ``_deg``, ``_m``, ``_mps``, ``_gauss``; booleans
are 0 or 1).
"""

from __future__ import annotations

from typing import Callable, Mapping

SENSORS = ("accel_sd_mps2", "gyro_sd_radps", "noise_throttle", "accel_bias_x", "accel_bias_y", "accel_bias_z",
           "gyro_bias_x", "gyro_bias_y", "gyro_bias_z", "compass_sd_gauss", "baro_on", "baro_sd_m", "baro_glitch_m",
           "home_alt_m", "field_n_gauss", "field_e_gauss", "field_d_gauss")
#: the land detector's: the vehicle's weight and its thresholds
LAND = ("weight_n", "alt_m", "speed_mps", "time_s", "thrust_fraction")
#: the launch recovery check: recovering (0/1), the point, the tilt before, the criterion
LAUNCH = ("recovering", "point_n", "point_e", "point_d", "tilt0_deg", "radius_m", "alt_m", "speed_mps", "tilt_deg",
          "hold_s")
#: GUIDED: holding a point or on a path (start, unit direction, length, its speed and acceleration, end)
GUIDED = ("on_path", "hold_n", "hold_e", "hold_d", "heading_rad", "start_n", "start_e", "start_d", "dir_n", "dir_e",
          "dir_d", "length_m", "v_max_mps", "a_max_mps2", "end_n", "end_e", "end_d", "leash_m", "end_tol_m")
#: the estimator: on (0/1), x (the estimator's state, as :class:`~sitl.autopilot.estimator.Estimator` holds it),
#: the GPS-derived acceleration, its constants, the baro reference (NaN: none yet), the history's shift
ESTIMATOR = ("on", "q_w", "q_x", "q_y", "q_z", "pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "gyro_bias_x",
             "gyro_bias_y", "gyro_bias_z", "accel_bias_d", "gps_accel_n", "gps_accel_e", "gps_accel_d", "g_mps2",
             "kp_tilt", "kp_yaw", "ki_bias", "tilt_trust", "field_heading_rad", "baro_ref_m", "baro_k1", "baro_k2",
             "baro_k3", "shift_0", "shift_1", "shift_2", "shift_3")
#: the battery: its state, the motor constant k_m, the pack, the tick's period (µs), the cell curve
BATTERY = ("consumed_mah", "voltage_v", "current_a", "k_m", "capacity_mah", "cells", "efficiency", "avionics_a",
           "resistance_ohm", "voltage_scale", "period_us", *(f"soc_{i}" for i in range(12)),
           *(f"cell_v_{i}" for i in range(12)))
#: the launch monitor: mode (0 none, 1 tracking, 2 the rocket only), its start, the pre-launch pose, the
#: recovery criterion, the observation limit, its period
MONITOR = ("mode", "t0_us", "pitch0_rad", "point_n", "point_e", "tilt0_deg", "launch_alt_m", "radius_m", "alt_m",
           "speed_mps", "tilt_deg", "hold_s", "limit_s", "point_d", "period_us")

#: the battery's state leads its block (the rest are constants): a batch replaces just these
BATTERY_STATE = ("consumed_mah", "voltage_v", "current_a")
assert BATTERY[:3] == BATTERY_STATE

LAYOUTS: dict[str, tuple[str, ...]] = {"sensors": SENSORS, "land": LAND, "launch": LAUNCH, "guided": GUIDED,
                                       "estimator": ESTIMATOR, "battery": BATTERY, "monitor": MONITOR}


_FIELDS = {block: frozenset(names) for block, names in LAYOUTS.items()}


def pack(block: str, values: Mapping[str, float]) -> tuple[float, ...]:
    """``block``'s constants in the layout's order, from ``values`` by name (KeyError naming what is
    missing or unknown).  Called for every quiet batch (ten a simulated second): one set comparison
    and one pass over the names."""
    names = LAYOUTS[block]
    if values.keys() != _FIELDS[block]:
        missing = [n for n in names if n not in values]
        extra = [n for n in values if n not in _FIELDS[block]]
        raise KeyError(f"quiet layout {block!r}: missing {missing}, unknown {extra}")
    return tuple(map(float, map(values.__getitem__, names)))


class CachedBlock:
    """A block packed again only when its inputs change (most stay the same from batch to batch, and
    a batch's Python costs as much as its C): :meth:`get` compares a plain tuple of the inputs first."""

    def __init__(self, block: str) -> None:
        self.block = block
        self._key: tuple | None = None
        self._packed: tuple[float, ...] = ()

    def get(self, key: tuple, values: Callable[[], Mapping[str, float]]) -> tuple[float, ...]:
        """The packed block for inputs ``key``; ``values()`` (by name) is called only when they changed."""
        if key != self._key:
            self._packed = pack(self.block, values())
            self._key = key
        return self._packed


def series(prefix: str, values: "tuple[float, ...] | list[float]") -> dict[str, float]:
    """``{prefix_0: values[0], prefix_1: values[1], ...}``."""
    return {f"{prefix}_{i}": float(v) for i, v in enumerate(values)}


def vector(prefix: str, v: tuple[float, float, float], axes: str = "ned") -> dict[str, float]:
    """``{prefix_n: v[0], prefix_e: v[1], prefix_d: v[2]}`` (``axes`` "xyz" for a body vector)."""
    return {f"{prefix}_{a}": float(x) for a, x in zip(axes, v)}
