"""Position → velocity → acceleration (ArduCopter's ``AC_PosControl``), in NED.

A :class:`NavTarget` says, per axis group, what to control:

* horizontal: ``POS`` (track ``pos_ned_m`` with a velocity feedforward), ``VEL``
  (track ``vel_ned_mps``) or ``ANGLE`` (the pilot's lean angles, no position loop);
* vertical: ``POS`` (track the down coordinate), ``RATE`` (a climb rate) or
  ``THRUST`` (a throttle fraction of hover thrust, STABILIZE).

The position loop uses the sqrt controller (linear close in, braking-limited
further out) and clamps speeds; the velocity loop is a PI with anti-windup
whose output is the acceleration the attitude controller must produce.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.autopilot.control.pid import PID, sqrt_controller
from sitl.core.frames import Vec3
from sitl.core.params import ParamDef, ParamStore

POS, VEL, ANGLE = "pos", "vel", "angle"
#: the velocity loops' derivative filter (Hz), ArduCopter's PSC_VELXY_FLTD default
VEL_D_FILTER_HZ = 5.0
RATE, THRUST = "rate", "thrust"

PARAMS = (
    # ArduCopter's AC_PosControl names, units and defaults (its velocity loops' D filters are
    # 5 Hz, PSC_VELXY_FLTD's default, here fixed: :data:`VEL_D_FILTER_HZ`).  The vertical has no
    # acceleration loop (PSC_ACCZ_*): the model-based collective gives the thrust that makes the
    # asked acceleration, and PSC_VELZ_I (0 in ArduCopter, whose PSC_ACCZ_I integrates instead)
    # takes up what the model misses.
    ParamDef("PSC_POSXY_P", 1.0, 0.1, 5.0, "1/s", "Horizontal position loop: speed per metre of error"),
    ParamDef("PSC_VELXY_P", 2.0, 0.1, 10.0, "1/s", "Horizontal velocity loop: acceleration per m/s of error"),
    ParamDef("PSC_VELXY_I", 1.0, 0.0, 10.0, "1/s^2", "Horizontal velocity loop integral gain"),
    ParamDef("PSC_VELXY_D", 0.25, 0.0, 2.0, "", "Horizontal velocity loop derivative gain (s)"),
    ParamDef("PSC_VELXY_IMAX", 1000.0, 0.0, 4500.0, "cm/s/s", "Horizontal velocity loop: largest integrator output"),
    ParamDef("PSC_POSZ_P", 1.0, 0.1, 5.0, "1/s", "Vertical position loop: climb rate per metre of error"),
    ParamDef("PSC_VELZ_P", 5.0, 0.5, 15.0, "1/s", "Vertical velocity loop: acceleration per m/s of error"),
    ParamDef("PSC_VELZ_I", 2.0, 0.0, 15.0, "1/s^2", "Vertical velocity loop integral gain"),
    ParamDef("WPNAV_ACCEL", 250, 50, 500, "cm/s/s", "Horizontal acceleration of waypoint navigation"),
    ParamDef("WPNAV_ACCEL_Z", 100, 50, 500, "cm/s/s", "Vertical acceleration of waypoint navigation"),
    ParamDef("WPNAV_SPEED", 1000, 20, 2000, "cm/s", "Horizontal speed of waypoint navigation"),
    ParamDef("WPNAV_SPEED_UP", 250, 10, 1000, "cm/s", "Climb speed of waypoint navigation"),
    ParamDef("WPNAV_SPEED_DN", 150, 10, 500, "cm/s", "Descent speed of waypoint navigation"),
)


@dataclass(frozen=True, slots=True)
class NavLimits:
    """Navigation speeds and accelerations (SI), from the WPNAV_* parameters."""

    speed_h_mps: float
    speed_up_mps: float
    speed_dn_mps: float
    accel_h_mps2: float
    accel_z_mps2: float


@dataclass(slots=True)
class NavTarget:
    """What the position controller should do this tick (see the module docstring)."""

    horizontal: str = POS
    vertical: str = POS
    pos_ned_m: Vec3 = (0.0, 0.0, 0.0)
    vel_ned_mps: Vec3 = (0.0, 0.0, 0.0)
    roll_pitch_rad: tuple[float, float] = (0.0, 0.0)
    thrust_fraction: float = 1.0
    yaw_rad: float = 0.0
    yaw_rate_radps: float = 0.0
    #: speed limits for the position loop (m/s); None = the WPNAV defaults
    speed_h_mps: float | None = None
    speed_up_mps: float | None = None
    speed_dn_mps: float | None = None


class PositionController:
    """The outer loops, NED; ``update()`` returns the acceleration to produce."""

    def __init__(self, params: ParamStore) -> None:
        self.params = params
        self.vel_pid = [PID(1.0, d_filter_hz=VEL_D_FILTER_HZ) for _ in range(3)]
        self.reload()
        params.on_change(lambda _n, _v: self.reload())

    def reload(self) -> None:
        """Refresh gains and limits from the parameters."""
        p = self.params
        self.pos_xy_p, self.pos_z_p = p.get("PSC_POSXY_P"), p.get("PSC_POSZ_P")
        for pid in self.vel_pid[:2]:
            pid.kp, pid.ki, pid.kd = p.get("PSC_VELXY_P"), p.get("PSC_VELXY_I"), p.get("PSC_VELXY_D")
            pid.i_max = p.get_si("PSC_VELXY_IMAX")
        z = self.vel_pid[2]
        z.kp, z.ki, z.i_max = p.get("PSC_VELZ_P"), p.get("PSC_VELZ_I"), 4.0
        self.accel_xy_mps2 = p.get_si("WPNAV_ACCEL")
        self.accel_z_mps2 = p.get_si("WPNAV_ACCEL_Z")
        self.speed_h_mps = p.get_si("WPNAV_SPEED")
        self.speed_up_mps = p.get_si("WPNAV_SPEED_UP")
        self.speed_dn_mps = p.get_si("WPNAV_SPEED_DN")
        self.limits = NavLimits(self.speed_h_mps, self.speed_up_mps, self.speed_dn_mps,
                                self.accel_xy_mps2, self.accel_z_mps2)

    def reset(self, horizontal: bool = True, vertical: bool = True) -> None:
        """Forget the integrators."""
        if horizontal:
            self.vel_pid[0].reset()
            self.vel_pid[1].reset()
        if vertical:
            self.vel_pid[2].reset()

    def velocity_target(self, t: NavTarget, pos: Vec3) -> Vec3:
        """The velocity the position loop asks for (NED, m/s)."""
        vh = t.speed_h_mps if t.speed_h_mps is not None else self.speed_h_mps
        if t.horizontal == POS:
            en, ee = t.pos_ned_m[0] - pos[0], t.pos_ned_m[1] - pos[1]
            dist = math.sqrt(en * en + ee * ee)  # written out, as the C twin (not hypot: see attitude.py)
            s = sqrt_controller(dist, self.pos_xy_p, self.accel_xy_mps2)
            vn = t.vel_ned_mps[0] + (s * en / dist if dist > 1e-9 else 0.0)
            ve = t.vel_ned_mps[1] + (s * ee / dist if dist > 1e-9 else 0.0)
        else:
            vn, ve = t.vel_ned_mps[0], t.vel_ned_mps[1]
        sp = math.sqrt(vn * vn + ve * ve)
        if sp > vh > 0.0:
            vn, ve = vn * vh / sp, ve * vh / sp
        up = t.speed_up_mps if t.speed_up_mps is not None else self.speed_up_mps
        dn = t.speed_dn_mps if t.speed_dn_mps is not None else self.speed_dn_mps
        if t.vertical == POS:
            vd = t.vel_ned_mps[2] + sqrt_controller(t.pos_ned_m[2] - pos[2], self.pos_z_p, self.accel_z_mps2 * 2.0)
        else:
            vd = t.vel_ned_mps[2]
        vd = max(-up, min(dn, vd))
        return (vn, ve, vd)

    def update(self, t: NavTarget, pos: Vec3, vel: Vec3, dt_s: float, freeze_xy: bool = False,
               freeze_z: bool = False) -> Vec3:
        """Desired acceleration (NED, m/s²) for target ``t``."""
        vt = self.velocity_target(t, pos)
        an = self.vel_pid[0].update(vt[0] - vel[0], dt_s, freeze_xy)
        ae = self.vel_pid[1].update(vt[1] - vel[1], dt_s, freeze_xy)
        ad = self.vel_pid[2].update(vt[2] - vel[2], dt_s, freeze_z)
        return (an, ae, ad)
