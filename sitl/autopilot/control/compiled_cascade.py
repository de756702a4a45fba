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
    gains (42)   0 PSC_POSXY_P  1 PSC_POSZ_P  2 accel xy  3 accel z  4 speed h  5 up  6 down
                 7 ANGLE_MAX (rad)  8..10 ATC_ANG_*_P  11..13 rate limits (rad/s)  14 rate D filter (Hz)
                 15 velocity D filter (Hz)  16 MIN_TILT_COS (cascade.py)  17 MIN_UP_FORCE_G (attitude.py)
                 18.. six PIDs (kp, ki, kd, i_max): velocity N, E, D, then rate roll, pitch, yaw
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
N_GAINS = 42
NAN = float("nan")

step: Callable | None = None
#: "c" when the compiled cascade runs the tick, "python" otherwise.
ENGINE = "python"
if wants_compiled("CONTROL"):
    try:
        from sitl.autopilot.control._cascade import step  # type: ignore[no-redef]  # noqa: F401 - the twin
        ENGINE = "c"
    except ImportError:  # not built (no compiler at install time): the Python cascade runs
        pass


def vertical_code(vertical: str) -> float:
    """The vertical mode's number in the target layout."""
    return 0.0 if vertical == POS else 2.0 if vertical == THRUST else 1.0
