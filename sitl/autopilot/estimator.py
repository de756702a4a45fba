"""The navigation estimate the autopilot flies on, made from the sensors, as ArduCopter's EKF.

Not a full EKF: the two halves ArduPilot used before it had one, which are cheap
and respectable.

* **Attitude**: a complementary filter on SO(3) (Mahony's, DCM's idea): the gyro,
  less its estimated bias, is integrated; the accelerometer pulls the estimate
  toward the attitude at which the measured specific force matches the one the
  GPS velocity's change implies (so sustained acceleration does not tilt it, as
  DCM does; a reading far from that, a recoil or a bump, is not trusted); the
  compass pulls the heading.
* **Position and velocity**: ArduPilot's third-order complementary filter
  (AP_InertialNav): the specific force rotated to NED, plus gravity, is
  integrated; the barometer corrects the height and the GPS the horizontal
  position and velocity, each through gains of time constants ``TC_XY_S`` and
  ``TC_Z_S``.  A GPS solution is ``SIM_GPS1_LAG_MS`` old when it arrives: it is
  compared with the estimate *of that moment* (kept in a short history) and the
  correction applied now, so the lag costs no accuracy.

Health, as EKF_STATUS_REPORT shows it: test ratios (0 good, 1 at the gate) for the
velocity and the horizontal and vertical position, from the innovations and from
how long the GPS has been silent; the flags drop position when it has been
silent for :data:`GPS_TIMEOUT_S`.  ``AHRS_EKF_TYPE`` 10 (ArduPilot SITL's option)
makes the autopilot fly on the simulator's truth instead.

The prediction that runs every tick is :mod:`.estimator_kernel` (compiled when
it can be); this class keeps the state, the corrections and the health.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from sitl.autopilot import estimator_kernel
from sitl.core.frames import Quat, Vec3, quat_conjugate, quat_multiply
from sitl.core.history import History
from sitl.core.params import INT8, ParamDef
from sitl.physics.sensors import FIX_3D, MAG_NED_GAUSS, Readings

PARAMS: tuple[ParamDef, ...] = (
    ParamDef("AHRS_EKF_TYPE", 3, 0, 10, "", "Navigation: 2 or 3 the estimator, 10 the simulator's truth",
             ptype=INT8),
    ParamDef("FS_EKF_ACTION", 1, 1, 3, "", "Estimate failsafe: 1 LAND, 2 ALT_HOLD, 3 LAND even in STABILIZE",
             ptype=INT8),
    ParamDef("FS_EKF_THRESH", 0.8, 0.0, 1.0, "", "Estimate failsafe: test ratio above which the estimate is bad "
                                                 "(0: off)"),
)

TRUTH = 10
#: The state x's fields in order, by the names the quiet C loop's estimator block gives them.
QUIET_X_NAMES = ("q_w", "q_x", "q_y", "q_z", "pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "gyro_bias_x",
                 "gyro_bias_y", "gyro_bias_z", "accel_bias_d")
#: :meth:`Estimator.quiet_layout`'s fields, in its order (checked against the C loop's at import).
QUIET_FIELDS = ("on", *QUIET_X_NAMES, "gps_accel_n", "gps_accel_e", "gps_accel_d", "g_mps2", "kp_tilt", "kp_yaw",
                "ki_bias", "tilt_trust", "field_heading_rad", "baro_ref_m", "baro_k1", "baro_k2", "baro_k3",
                "shift_0", "shift_1", "shift_2", "shift_3")
#: Complementary-filter gains of the attitude (1/s): accelerometer tilt, compass heading, gyro bias.
KP_TILT, KP_YAW, KI_BIAS = 0.1, 0.05, 0.002
#: Time constants of the navigation filter (AP_InertialNav's TC_XY and TC_Z).
TC_XY_S, TC_Z_S = 2.5, 5.0
#: The GPS is stale (no horizontal position) after this long without a solution.
GPS_TIMEOUT_S = 1.0
#: Test ratios reach 1 when the GPS has been silent this long, or an innovation is this large.
SILENCE_GATE_S = 2.0
POS_GATE_M, VEL_GATE_MPS, ALT_GATE_M = 5.0, 1.5, 5.0
#: The accelerometer corrects the tilt only when its reading is within this fraction of what is expected.
TILT_TRUST_FRACTION = 0.3
HISTORY_S = 0.6
#: The baro's third-order gains (AP_InertialNav's, from TC_Z_S).
BARO_K1, BARO_K2, BARO_K3 = 3.0 / TC_Z_S, 3.0 / TC_Z_S ** 2, 1.0 / TC_Z_S ** 3
#: The heading of the earth's field the compass should see (rad from north).
MAG_HEADING_RAD = math.atan2(MAG_NED_GAUSS[1], MAG_NED_GAUSS[0])
#: The GPS-derived acceleration is low-passed with this time constant (s).
GPS_ACCEL_FILTER_S = 0.2
G = 9.80665


@dataclass(frozen=True, slots=True)
class Health:
    """Test ratios (0 good, 1 at the gate) and whether each part of the estimate is usable."""

    velocity_ratio: float
    pos_horiz_ratio: float
    pos_vert_ratio: float
    compass_ratio: float
    horizontal_ok: bool
    vertical_ok: bool


class Estimator:
    """Attitude, position and velocity from the sensors (see the module docstring).

    The state is one flat list ``x`` (:mod:`.estimator_kernel`'s layout), so the
    per-tick prediction can run compiled; :attr:`q`, :attr:`pos`, :attr:`vel`
    read it.
    """

    def __init__(self, home_alt_m: float, gravity_mps2: float = G) -> None:
        self.home_alt_m = home_alt_m
        self.g = gravity_mps2
        self.reset((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), 0)

    def reset(self, pos: Vec3, vel: Vec3, q: Quat, t_us: int) -> None:
        """Start from a known state (the vehicle was initialised there, as after boot)."""
        self.x = [*q, *pos, *vel, 0.0, 0.0, 0.0, 0.0]
        self.omega: Vec3 = (0.0, 0.0, 0.0)
        self.accel_ned: Vec3 = (0.0, 0.0, 0.0)
        self.t_us = t_us
        #: (t, north, east, v north, v east) of the estimate at each tick, less :attr:`_shift` then
        self._history = History(4, HISTORY_S * 1e6)
        #: the horizontal corrections applied so far (north, east, v north, v east): an entry of the
        #: history, corrected as if they had been applied then, is entry + shift now
        self._shift = [0.0, 0.0, 0.0, 0.0]
        self._last_gps_us = t_us
        self._gps_seen = False
        self._innov = [0.0, 0.0, 0.0]
        self._baro_ref: float | None = None
        self._baro_innov = 0.0
        #: the acceleration the GPS velocity shows (NED, m/s², low-passed): what the tilt is checked against
        self._gps_accel = [0.0, 0.0, 0.0]
        self._last_gps_vel: Vec3 | None = None

    @property
    def q(self) -> Quat:
        """Attitude (w, x, y, z), body FRD → NED."""
        x = self.x
        return (x[0], x[1], x[2], x[3])

    @property
    def pos(self) -> Vec3:
        """Position NED from home (m)."""
        x = self.x
        return (x[4], x[5], x[6])

    @property
    def vel(self) -> Vec3:
        """Velocity NED (m/s)."""
        x = self.x
        return (x[7], x[8], x[9])

    @property
    def gyro_bias(self) -> Vec3:
        """The gyro bias learnt so far (rad/s, FRD)."""
        x = self.x
        return (x[10], x[11], x[12])

    # --- the step --------------------------------------------------------------------------

    def update(self, r: Readings, dt_s: float) -> None:
        """One control tick: predict from the IMU and compass, correct from the baro and GPS."""
        if dt_s <= 0.0:
            return
        self.t_us = r.t_us
        f, g, m, a = r.imu.accel_frd_mps2, r.imu.gyro_frd_radps, r.mag_frd_gauss, self._gps_accel
        out = estimator_kernel.predict_fn(
            self.x, (f[0], f[1], f[2], g[0], g[1], g[2], m[0], m[1], m[2]),
            (a[0], a[1], a[2] - self.g, self.g, KP_TILT, KP_YAW, KI_BIAS, TILT_TRUST_FRACTION, MAG_HEADING_RAD),
            dt_s)
        x = self.x
        x[:] = out[:14]
        self.omega = out[14:17]
        self.accel_ned = out[17:20]
        if r.baro is not None:
            self._baro(r.baro.altitude_m, dt_s)
        sh = self._shift
        self._history.append(r.t_us, (x[4] - sh[0], x[5] - sh[1], x[7] - sh[2], x[8] - sh[3]))
        if r.gps is not None and r.gps.fix_type >= FIX_3D:
            self._gps(r)

    def _baro(self, alt: float, dt_s: float) -> None:
        """Correct the height from the barometer's pressure altitude ``alt`` (m AMSL)."""
        if self._baro_ref is None:
            self._baro_ref = alt + self.x[6]  # the baro's reading of home, from the first sample
        x = self.x
        err = (self._baro_ref - alt) - x[6]  # measured down − estimated down
        self._baro_innov = err
        x[6] += BARO_K1 * err * dt_s
        x[9] += BARO_K2 * err * dt_s
        x[13] -= BARO_K3 * err * dt_s

    def _gps(self, r: Readings) -> None:
        gps = r.gps
        assert gps is not None
        # The estimate at the moment the solution describes.
        past = self._history.at_or_before(gps.t_us)
        dt = (r.t_us - self._last_gps_us) * 1e-6 if self._gps_seen else 0.0
        self._last_gps_us, self._gps_seen = r.t_us, True
        if self._last_gps_vel is not None and 0.0 < dt <= GPS_TIMEOUT_S:
            a = dt / (dt + GPS_ACCEL_FILTER_S)
            for i in range(3):
                raw = (gps.vel_ned_mps[i] - self._last_gps_vel[i]) / dt
                self._gps_accel[i] += a * (raw - self._gps_accel[i])
        self._last_gps_vel = gps.vel_ned_mps
        sh = self._shift
        ip = (gps.pos_ned_m[0] - (past[1] + sh[0]), gps.pos_ned_m[1] - (past[2] + sh[1]))
        iv = (gps.vel_ned_mps[0] - (past[3] + sh[2]), gps.vel_ned_mps[1] - (past[4] + sh[3]))
        self._innov = [math.hypot(*ip), math.hypot(*iv), 0.0]
        x = self.x
        if dt <= 0.0 or dt > GPS_TIMEOUT_S:
            # The first solution, or the first after an outage: take its position and velocity.
            x[4] += ip[0]
            x[5] += ip[1]
            x[7] += iv[0]
            x[8] += iv[1]
            self._shift_history(ip, iv)
            return
        k1 = min(1.0, 3.0 / TC_XY_S * dt)
        kv = min(1.0, 3.0 / TC_XY_S ** 2 * dt)
        kvv = min(1.0, 2.0 / TC_XY_S * dt)
        dp = (k1 * ip[0], k1 * ip[1])
        dv = (kv * ip[0] + kvv * iv[0], kv * ip[1] + kvv * iv[1])
        x[4] += dp[0]
        x[5] += dp[1]
        x[7] += dv[0]
        x[8] += dv[1]
        self._shift_history(dp, dv)

    def _shift_history(self, dp: tuple[float, float], dv: tuple[float, float]) -> None:
        """A correction now applies to the whole history too (see :attr:`_shift`)."""
        sh = self._shift
        sh[0] += dp[0]
        sh[1] += dp[1]
        sh[2] += dv[0]
        sh[3] += dv[1]

    # -- quiet flight (sitl.runtime.quiet): the state its C loop reads and hands back ------------
    @property
    def baro_ref(self) -> float | None:
        """The barometer's reading of home (m), from its first sample (None before it)."""
        return self._baro_ref

    def quiet_layout(self, on: bool) -> tuple[float, ...]:
        """The C loop's estimator block, in the order :data:`QUIET_FIELDS` names (the quiet loop checks
        those names against its layout at import; this block changes every batch, so it is built in
        place rather than by name)."""
        ga, sh = self._gps_accel, self._shift
        return (1.0 if on else 0.0, *self.x, ga[0], ga[1], ga[2], self.g, KP_TILT, KP_YAW, KI_BIAS,
                TILT_TRUST_FRACTION, MAG_HEADING_RAD, math.nan if self._baro_ref is None else self._baro_ref,
                BARO_K1, BARO_K2, BARO_K3, sh[0], sh[1], sh[2], sh[3])

    def quiet_carried(self) -> tuple[float, ...]:
        """What the C loop carries from tick to tick (7): rates (3), acceleration NED (3), baro innovation."""
        return (*self.omega, *self.accel_ned, self._baro_innov)

    def resume_after_quiet(self, x: Sequence[float], carried: Sequence[float], t_us: int, rows: bytes) -> None:
        """Take back the C loop's estimate: ``x`` (14), ``carried`` as :meth:`quiet_carried`, the tick's
        time and the history's rows (``bytes`` of doubles)."""
        self.x[:] = x
        self.omega = (carried[0], carried[1], carried[2])
        self.accel_ned = (carried[3], carried[4], carried[5])
        self._baro_innov = carried[6]
        self.t_us = t_us
        self._history.extend_bytes(rows, t_us)

    def jump(self, before_q: Quat, after_q: Quat, dv_ned_mps: Vec3) -> None:
        """The vehicle's state changed within one tick (an impulse, the thesis's state jump).

        A real IMU reports the angle and velocity it integrated over each sample, so
        even a change shorter than a tick reaches the estimate; our IMU samples rates
        and forces at the tick and would miss it.  The estimate is given the same
        rotation and velocity change instead, keeping its own errors.
        """
        dq = quat_multiply(after_q, quat_conjugate(before_q))
        w, qx, qy, qz = quat_multiply(dq, self.q)
        n = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
        x = self.x
        x[0:4] = (w / n, qx / n, qy / n, qz / n)
        for i in range(3):
            x[7 + i] += dv_ned_mps[i]
        self._shift_history((0.0, 0.0), (dv_ned_mps[0], dv_ned_mps[1]))
        # The GPS velocity will step too: do not read that as an acceleration.
        self._last_gps_vel = None

    # --- what it says of itself -------------------------------------------------------------

    def health(self, now_us: int, baro_ok: bool) -> Health:
        """The test ratios and flags now."""
        silence = (now_us - self._last_gps_us) * 1e-6 if self._gps_seen else math.inf
        s = min(silence / SILENCE_GATE_S, 10.0)
        vel = max(s, self._innov[1] / VEL_GATE_MPS)
        pos = max(s, self._innov[0] / POS_GATE_M)
        vert = abs(self._baro_innov) / ALT_GATE_M if baro_ok else 10.0
        return Health(vel, pos, vert, 0.0, silence <= GPS_TIMEOUT_S, baro_ok)
