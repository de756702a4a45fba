"""Which engine runs the control tick: the Python cascade, or its C twin when it is built.

The Python modules of this package (``position.py``, ``attitude.py``, ``pid.py``,
``cascade.py``) are the reference.  ``_cascade.c`` is a translation of one
:meth:`ControlCascade.update` into C, built as an optional extension like the
physics kernel; the autopilot's 400 Hz tick is the largest cost of a
socket-free simulation, and in C it is a fraction of it.  ``SITL_CONTROL=python``
in the environment forces the Python engine.  ``tests/unit/test_control_engines.py``
flies both side by side.

The C function takes flat tuples; their layouts (indices)::

    target (16)  0 horizontal (0 POS, 1 VEL, 2 ANGLE)  1 vertical (0 POS, 1 RATE/VEL, 2 THRUST)
                 2..4 position NED  5..7 velocity NED  8 roll  9 pitch  10 thrust fraction
                 11 yaw  12 yaw rate  13 speed_h  14 speed_up  15 speed_dn (NaN: the WPNAV default)
    state (13)   position 0..2, velocity 3..5, quaternion 6..9, body rates 10..12
    gains (42)   by name: :data:`GAIN_NAMES` (CASCADE_GAINS in _cascade_core.h, checked equal at import)
    pid (24)     six PIDs (integral, last error, has a last error, D filter state)
    model (31)   0 mass  1 g  2..10 inertia (rows)  11 rotor max thrust  12..27 inverse allocation (rows)
                 28..30 rate output gain (rad/s² per unit of normalised rate output, x y z)

It returns ``(4 throttles, saturated, collective N, 4 desired quaternion, 24 pid state)``.
"""

from __future__ import annotations

from typing import Callable

from sitl.autopilot.control.position import ANGLE, POS, THRUST
from sitl.core.engines import wants_compiled

HORIZONTAL = {POS: 0.0, "vel": 1.0, ANGLE: 2.0}
NAN = float("nan")
_PID_FIELDS = ("kp", "ki", "kd", "i_max")
#: The gains' layout by name, in order: the compiled module's own list (CASCADE_GAINS in
#: _cascade_core.h) when it is built, and checked against this one at import; the packer fills
#: the tuple by these names, so a field out of place fails here instead of flying wrong.
GAIN_NAMES: tuple[str, ...] = (
    "pos_xy_p", "pos_z_p", "accel_xy_mps2", "accel_z_mps2", "speed_h_mps", "speed_up_mps", "speed_dn_mps",
    "angle_max_rad", "ang_p_roll", "ang_p_pitch", "ang_p_yaw", "rate_max_roll_radps", "rate_max_pitch_radps",
    "rate_max_yaw_radps", "rate_d_filter_hz", "vel_d_filter_hz", "min_tilt_cos", "min_up_force_g",
    "mix_yaw_bisections",
    *(f"{group}_{field}" for group in ("vel_n", "vel_e", "vel_d", "rate_roll", "rate_pitch", "rate_yaw")
      for field in _PID_FIELDS),
)
N_GAINS = len(GAIN_NAMES)

step: Callable | None = None
#: "c" when the compiled cascade runs the tick, "python" otherwise.
ENGINE = "python"
if wants_compiled("CONTROL"):
    try:
        from sitl.autopilot.control._cascade import GAIN_NAMES as _C_GAIN_NAMES
        from sitl.autopilot.control._cascade import step  # type: ignore[no-redef]  # noqa: F401 - the twin
        ENGINE = "c"
    except ImportError:  # not built (no compiler at install time): the Python cascade runs
        _C_GAIN_NAMES = GAIN_NAMES
    if tuple(_C_GAIN_NAMES) != GAIN_NAMES:
        raise ImportError("the compiled cascade's gains layout differs from compiled_cascade.GAIN_NAMES: "
                          f"{list(_C_GAIN_NAMES)} against {list(GAIN_NAMES)} (rebuild: pip install -e .)")


def pack_gains(values: dict[str, float]) -> tuple[float, ...]:
    """The gains tuple in the layout's order from ``values`` by name (KeyError naming what is missing)."""
    missing = [n for n in GAIN_NAMES if n not in values]
    extra = [n for n in values if n not in GAIN_NAMES]
    if missing or extra:
        raise KeyError(f"gains: missing {missing}, unknown {extra}")
    return tuple(float(values[n]) for n in GAIN_NAMES)


def vertical_code(vertical: str) -> float:
    """The vertical mode's number in the target layout."""
    return 0.0 if vertical == POS else 2.0 if vertical == THRUST else 1.0
