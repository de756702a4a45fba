"""The observation: what an onboard controller knows, as one float32 vector.

Frames: NED from home (x north, y east, z down) and the body's FRD; the quaternion rotates body
to NED, (w, x, y, z).  By default the vehicle's *estimate* (the autopilot's estimator, fed by the
simulated IMU, barometer, compass and GPS with their noise); ``observe_truth=True`` gives the
simulation's true state instead, in the same layout.

==========  ====  ==================================================================  ========
field       size  meaning                                                             unit
==========  ====  ==================================================================  ========
pos_err     3     position minus the setpoint, NED                                    m
vel         3     velocity, NED                                                       m/s
q           4     attitude quaternion (w, x, y, z), body FRD → NED                    1
omega       3     body rates (p, q, r), FRD                                           rad/s
setpoint    3     the position the autopilot holds (the launch point after a launch)  m NED
yaw_sp      1     the heading it holds, -π..π                                         rad
t_launch    1     time since the launch (0 before it)                                 s
phase       1     0 carrying, 1 open-loop window, 2 recovering, 3 recovered           1
throttle    1     the mean of the four rotor throttles commanded last                 0..1
==========  ====  ==================================================================  ========
"""

from __future__ import annotations

import math

import numpy as np

from sitl.autopilot.launch_sequence import LaunchPhase
from sitl.physics.model import VehicleState

FIELDS: tuple[tuple[str, int, str], ...] = (
    ("pos_err", 3, "m"), ("vel", 3, "m/s"), ("q", 4, "1"), ("omega", 3, "rad/s"), ("setpoint", 3, "m"),
    ("yaw_sp", 1, "rad"), ("t_launch", 1, "s"), ("phase", 1, "1"), ("throttle", 1, "1"),
)
SIZE = sum(n for _, n, _ in FIELDS)
#: where each field starts in the vector
INDEX: dict[str, slice] = {}
_i = 0
for _name, _n, _ in FIELDS:
    INDEX[_name] = slice(_i, _i + _n)
    _i += _n

#: the autopilot's launch phase → the observation's number (after DONE: recovered, or given up)
PHASE = {LaunchPhase.IDLE: 0.0, LaunchPhase.OPEN_LOOP: 1.0, LaunchPhase.RECOVERING: 2.0, LaunchPhase.DONE: 3.0}


#: each field's range; a value outside (a vehicle kilometres away, spinning at 50 rad/s) is clipped
#: into it, so the observation always lies in the Box
RANGES: dict[str, tuple[float, float]] = {
    "pos_err": (-1000.0, 1000.0), "vel": (-100.0, 100.0), "q": (-1.0, 1.0), "omega": (-50.0, 50.0),
    "setpoint": (-10000.0, 10000.0), "yaw_sp": (-4.0, 4.0), "t_launch": (0.0, 3600.0), "phase": (0.0, 3.0),
    "throttle": (0.0, 1.0),
}


def bounds() -> tuple[np.ndarray, np.ndarray]:
    """The observation Box's low and high (:data:`RANGES`)."""
    low = np.empty(SIZE, dtype=np.float32)
    high = np.empty(SIZE, dtype=np.float32)
    for name, (lo, hi) in RANGES.items():
        low[INDEX[name]], high[INDEX[name]] = lo, hi
    return low, high


LOW, HIGH = bounds()


def observe(state: VehicleState, setpoint_ned_m: tuple[float, float, float], yaw_sp_rad: float,
            t_launch_s: float, phase: float, throttle: tuple[float, ...]) -> np.ndarray:
    """The observation vector (float32, :data:`SIZE`) of ``state`` (an estimate or the truth)."""
    p, v, q, w = state.pos_ned_m, state.vel_ned_mps, state.q_wxyz, state.omega_frd_radps
    s = setpoint_ned_m
    mean_throttle = (throttle[0] + throttle[1] + throttle[2] + throttle[3]) * 0.25
    # A quaternion from the estimator may drift a hair off unit length: keep it inside the Box.
    qn = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) or 1.0
    obs = np.array((p[0] - s[0], p[1] - s[1], p[2] - s[2], v[0], v[1], v[2],
                    q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn, w[0], w[1], w[2], s[0], s[1], s[2],
                    math.remainder(yaw_sp_rad, math.tau), t_launch_s, phase, mean_throttle), dtype=np.float32)
    return np.minimum(np.maximum(obs, LOW, out=obs), HIGH, out=obs)
