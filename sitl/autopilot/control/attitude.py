"""Acceleration → attitude → body rate → torque, and the mixer to motor throttles.

The inner half of the cascade (ArduCopter's ``AC_AttitudeControl`` + motors):

1. a desired acceleration (NED) becomes a thrust direction, tilt-limited to
   ``ANGLE_MAX``, and a collective thrust ``m (a − g)`` projected on the body's
   actual thrust axis (so the mass in ``m`` is the thrust compensation);
2. the attitude error (quaternion) times ``ATC_ANG_*_P`` is a body-rate target,
   limited to ``ATC_RATE_*_MAX``;
3. a PID on the rate error (``ATC_RAT_*``, ArduCopter's normalised motor output) gives,
   through the airframe's geometry, an angular acceleration; torque ``τ = I α + ω × I ω``;
4. the mixer solves the inverse allocation for rotor thrusts, keeping roll and
   pitch ahead of yaw ahead of collective when a motor saturates.
"""

from __future__ import annotations

import math

from sitl.autopilot.control.control_model import ControlModel
from sitl.autopilot.control.pid import PID
from sitl.core.frames import Quat, Vec3, quat_conjugate, quat_multiply
from sitl.core.params import INT16, ParamDef, ParamStore

# ArduCopter's names, units, defaults and meaning.  The rate loops' output is ArduCopter's
# normalised motor output (a unit of roll output moves each motor's thrust by half the thrust of
# a motor at full throttle); :attr:`ControlModel.rate_output_gain` turns it into an angular
# acceleration for the model-based torque, so ATC_RAT_* values tuned on an ArduCopter act the
# same here.  ATC_RATE_*_MAX 0 means no limit, as there.
PARAMS = (
    ParamDef("ANGLE_MAX", 3000, 1000, 8000, "cdeg", "Maximum lean angle in all flight modes", ptype=INT16),
    ParamDef("ATC_ANG_RLL_P", 4.5, 1.0, 12.0, "1/s", "Roll angle controller: rate target per radian of error"),
    ParamDef("ATC_ANG_PIT_P", 4.5, 1.0, 12.0, "1/s", "Pitch angle controller: rate target per radian of error"),
    ParamDef("ATC_ANG_YAW_P", 4.5, 0.5, 12.0, "1/s", "Yaw angle controller: rate target per radian of error"),
    ParamDef("ATC_RATE_R_MAX", 0.0, 0.0, 1080.0, "deg/s", "Maximum roll rate target (0: no limit)"),
    ParamDef("ATC_RATE_P_MAX", 0.0, 0.0, 1080.0, "deg/s", "Maximum pitch rate target (0: no limit)"),
    ParamDef("ATC_RATE_Y_MAX", 0.0, 0.0, 1080.0, "deg/s", "Maximum yaw rate target (0: no limit)"),
    ParamDef("ATC_SLEW_YAW", 6000.0, 500.0, 18000.0, "cdeg/s", "Yaw rate of an automatic heading change"),
    *(pd for axis, (p, i, d, p_hi, i_hi, d_hi) in (("RLL", (0.135, 0.135, 0.0036, 0.5, 2.0, 0.05)),
                                                  ("PIT", (0.135, 0.135, 0.0036, 0.5, 2.0, 0.05)),
                                                  ("YAW", (0.18, 0.018, 0.0, 2.5, 1.0, 0.02)))
      for pd in (
          ParamDef(f"ATC_RAT_{axis}_P", p, 0.0, p_hi, "",
                   f"{axis} rate loop: motor output per rad/s of rate error (ArduCopter's units)"),
          ParamDef(f"ATC_RAT_{axis}_I", i, 0.0, i_hi, "", f"{axis} rate loop: integral gain (output per rad of error)"),
          ParamDef(f"ATC_RAT_{axis}_D", d, 0.0, d_hi, "", f"{axis} rate loop: derivative gain (output per rad/s²)"),
          ParamDef(f"ATC_RAT_{axis}_IMAX", 0.5, 0.0, 1.0, "", f"{axis} rate loop: largest integrator output"),
      )),
    ParamDef("MOT_SPIN_ARM", 0.10, 0.0, 0.3, "", "Motor throttle when armed and idle on the ground"),
    ParamDef("MOT_SPIN_MIN", 0.15, 0.0, 0.4, "", "Lowest motor throttle in flight"),
)
#: the rate loops' parameter prefixes, body x, y, z
RATE_AXES = ("ATC_RAT_RLL_", "ATC_RAT_PIT_", "ATC_RAT_YAW_")


def _quat_from_axes(xb: Vec3, yb: Vec3, zb: Vec3) -> Quat:
    """Quaternion of the rotation whose columns are the body axes in NED."""
    m00, m01, m02 = xb[0], yb[0], zb[0]
    m10, m11, m12 = xb[1], yb[1], zb[1]
    m20, m21, m22 = xb[2], yb[2], zb[2]
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return (0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    if m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        return ((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    if m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        return ((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
    return ((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)


#: The thrust never points down: the asked-for specific force keeps at least this fraction of g upward.
MIN_UP_FORCE_G = 0.1
#: A saturated mix keeps as much yaw as fits, found by bisecting the yaw share this many times (to
#: 1/4096 of the yaw asked; the compiled cascade gets the same count in its gains).
MIX_YAW_BISECTIONS = 12


def attitude_from_accel(accel_ned: Vec3, yaw_rad: float, g: float, angle_max_rad: float) -> tuple[Quat, Vec3]:
    """Desired attitude and specific-force vector for an NED acceleration and heading.

    The thrust must supply ``f = a − g`` (specific force, NED).  Its tilt from the
    vertical is limited to ``angle_max_rad`` by shrinking the horizontal part.
    """
    fx, fy, fz = accel_ned[0], accel_ned[1], accel_ned[2] - g
    fz = min(fz, -MIN_UP_FORCE_G * g)  # never ask for thrust pointing down
    h = math.sqrt(fx * fx + fy * fy)  # as _cascade_core.h: math.hypot and libm's hypot differ in the last bit
    h_max = -fz * math.tan(angle_max_rad)
    if h > h_max:
        fx, fy = fx * h_max / h, fy * h_max / h
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    zb = (-fx / n, -fy / n, -fz / n)  # thrust points along −z_body
    xc = (math.cos(yaw_rad), math.sin(yaw_rad), 0.0)
    yb = (zb[1] * xc[2] - zb[2] * xc[1], zb[2] * xc[0] - zb[0] * xc[2], zb[0] * xc[1] - zb[1] * xc[0])
    ny = math.sqrt(yb[0] ** 2 + yb[1] ** 2 + yb[2] ** 2)
    yb = (yb[0] / ny, yb[1] / ny, yb[2] / ny)
    xb = (yb[1] * zb[2] - yb[2] * zb[1], yb[2] * zb[0] - yb[0] * zb[2], yb[0] * zb[1] - yb[1] * zb[0])
    return _quat_from_axes(xb, yb, zb), (fx, fy, fz)


def collective_thrust(specific_force_ned: Vec3, q: Quat, mass_kg: float) -> float:
    """Thrust (N) along the body's actual thrust axis that best gives ``m f``."""
    w, x, y, z = q
    # Third column of R(q): the body z axis in NED.
    zb = (2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y))
    f = specific_force_ned
    return max(0.0, -mass_kg * (f[0] * zb[0] + f[1] * zb[1] + f[2] * zb[2]))


class AttitudeController:
    """Attitude and rate loops; ``torque()`` is called at the control rate."""

    def __init__(self, params: ParamStore) -> None:
        self.params = params
        self.rate_pid = [PID(1.0), PID(1.0), PID(1.0)]
        self.reload()
        params.on_change(lambda _n, _v: self.reload())

    def reload(self) -> None:
        """Refresh gains from the parameters (after a PARAM_SET)."""
        p = self.params
        self.angle_max_rad = p.get_si("ANGLE_MAX")
        self.ang_p = (p.get("ATC_ANG_RLL_P"), p.get("ATC_ANG_PIT_P"), p.get("ATC_ANG_YAW_P"))
        self.rate_max_radps = tuple(p.get_si(n) or math.inf for n in ("ATC_RATE_R_MAX", "ATC_RATE_P_MAX",
                                                                        "ATC_RATE_Y_MAX"))
        for pid, axis in zip(self.rate_pid, RATE_AXES):
            # Normalised motor output, as ArduCopter's; torque() scales it by the model.
            pid.kp, pid.ki, pid.kd = p.get(axis + "P"), p.get(axis + "I"), p.get(axis + "D")
            pid.i_max = p.get(axis + "IMAX")

    def reset(self) -> None:
        """Forget integrals (after an open-loop period or on the ground)."""
        for pid in self.rate_pid:
            pid.reset()

    def rate_target(self, q: Quat, q_des: Quat, yaw_rate_ff: float = 0.0) -> Vec3:
        """Body-rate target (FRD, rad/s) that turns ``q`` toward ``q_des``."""
        e = quat_multiply(quat_conjugate(q), q_des)
        if e[0] < 0.0:
            e = (-e[0], -e[1], -e[2], -e[3])
        # Rotation vector of the error: axis · angle, with angle = 2 atan2(|v|, w).
        vn = math.sqrt(e[1] * e[1] + e[2] * e[2] + e[3] * e[3])
        k = 2.0 * math.atan2(vn, e[0]) / vn if vn > 1e-12 else 2.0
        out = []
        for i in range(3):
            r = self.ang_p[i] * k * e[i + 1] + (yaw_rate_ff if i == 2 else 0.0)
            out.append(max(-self.rate_max_radps[i], min(self.rate_max_radps[i], r)))
        return (out[0], out[1], out[2])

    def torque(self, rate_target: Vec3, omega: Vec3, model: ControlModel, dt_s: float,
               freeze: bool = False) -> Vec3:
        """Body torque (N·m) from the rate error: ``I α + ω × I ω``, α the rate loops' output as an
        angular acceleration (:attr:`ControlModel.rate_output_gain`)."""
        b = model.rate_output_gain
        alpha = [self.rate_pid[i].update(rate_target[i] - omega[i], dt_s, freeze) * b[i] for i in range(3)]
        (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = model.inertia_kgm2
        p, q, r = omega
        hx, hy, hz = i00 * p + i01 * q + i02 * r, i10 * p + i11 * q + i12 * r, i20 * p + i21 * q + i22 * r
        return (
            i00 * alpha[0] + i01 * alpha[1] + i02 * alpha[2] + (q * hz - r * hy),
            i10 * alpha[0] + i11 * alpha[1] + i12 * alpha[2] + (r * hx - p * hz),
            i20 * alpha[0] + i21 * alpha[1] + i22 * alpha[2] + (p * hy - q * hx),
        )


def mix(collective_n: float, torque_frd_nm: Vec3, model: ControlModel,
        spin_min: float) -> tuple[tuple[float, float, float, float], bool]:
    """Rotor throttles (0..1) for a wrench, and whether the mixer had to give way.

    Rotor thrust is held inside ``[T_min, T_max]``: yaw is cut first, then roll and
    pitch are scaled, and the collective slides to fit what is left.
    """
    t_max = model.rotor_max_thrust_n
    t_min = t_max * spin_min * spin_min
    inv = model.alloc_inv
    tx, ty, tz = torque_frd_nm
    (a0, a1, a2, a3), (b0, b1, b2, b3), (c0, c1, c2, c3), (d0, d1, d2, d3) = inv
    t1 = a0 * collective_n + a1 * tx + a2 * ty + a3 * tz
    t2 = b0 * collective_n + b1 * tx + b2 * ty + b3 * tz
    t3 = c0 * collective_n + c1 * tx + c2 * ty + c3 * tz
    t4 = d0 * collective_n + d1 * tx + d2 * ty + d3 * tz
    if t_min <= t1 <= t_max and t_min <= t2 <= t_max and t_min <= t3 <= t_max and t_min <= t4 <= t_max:
        # The usual case, nothing saturates: the exact inverse, thrust ∝ throttle².
        k = 1.0 / t_max
        return (math.sqrt(t1 * k), math.sqrt(t2 * k), math.sqrt(t3 * k), math.sqrt(t4 * k)), False

    def diff(sx: float, sy: float, sz: float) -> list[float]:
        return [row[1] * sx + row[2] * sy + row[3] * sz for row in inv]

    base = [row[0] * collective_n for row in inv]
    span = t_max - t_min
    d = diff(tx, ty, tz)
    saturated = False
    if max(d) - min(d) > span:
        saturated = True
        d_rp = diff(tx, ty, 0.0)
        if max(d_rp) - min(d_rp) > span:
            k = span / (max(d_rp) - min(d_rp))
            d = [k * v for v in d_rp]
        else:
            # Keep as much yaw as fits: bisect the yaw share.
            lo, hi = 0.0, 1.0
            for _ in range(MIX_YAW_BISECTIONS):
                mid = 0.5 * (lo + hi)
                trial = diff(tx, ty, mid * tz)
                if max(trial) - min(trial) <= span:
                    lo = mid
                else:
                    hi = mid
            d = diff(tx, ty, lo * tz)
    thrusts = [b + v for b, v in zip(base, d)]
    shift = 0.0
    if max(thrusts) > t_max:
        shift = t_max - max(thrusts)
    if min(thrusts) + shift < t_min:
        shift = t_min - min(thrusts)
    if shift:
        saturated = True
    out = tuple(math.sqrt(max(t + shift, 0.0) / t_max) for t in thrusts)
    return out, saturated  # type: ignore[return-value]  # four throttles built by a comprehension: mypy sees a list
