"""The whole control cascade for one tick: a NavTarget in, four motor throttles out.

position → velocity → acceleration (:mod:`.position`) → attitude and collective
thrust → body rates → torque (:mod:`.attitude`) → the mixer.  The horizontal
and vertical groups of the target choose which loops run (see
:class:`~sitl.autopilot.control.position.NavTarget`).  When the mixer had to
give way last tick, the integrators are frozen (anti-windup).

When the C twin of this tick is built (:mod:`.engine`), :meth:`ControlCascade.update`
runs it, with the PID states kept as one flat list; otherwise the Python
controllers run.  Both give the same throttles.
"""

from __future__ import annotations

import math
from typing import Sequence

from sitl.autopilot.control import compiled_cascade as engine
from sitl.autopilot.control.attitude import (
    MIN_UP_FORCE_G,
    MIX_YAW_BISECTIONS,
    AttitudeController,
    attitude_from_accel,
    collective_thrust,
    mix,
)
from sitl.autopilot.control.control_model import ControlModel
from sitl.autopilot.control.position import ANGLE, THRUST, NavTarget, PositionController
from sitl.core.frames import Quat, Vec3, quat_from_euler
from sitl.core.params import ParamStore

#: STABILIZE and ALT_HOLD divide the collective by the tilt's cosine, never by less than this.
MIN_TILT_COS = 0.5


class ControlCascade:
    """The controllers and their shared anti-windup state."""

    def __init__(self, params: ParamStore, use_c: bool | None = None) -> None:
        self.params = params
        self.attitude = AttitudeController(params)
        self.position = PositionController(params)
        #: the compiled tick when it is built (``use_c`` None), or as asked
        self._c_step = engine.step if use_c is None or use_c else None
        if use_c and engine.step is None:
            raise RuntimeError("the compiled control cascade is not built")
        self._pid_state = [0.0] * 24
        self._models: dict[int, tuple[float, ...]] = {}
        self.saturated = False
        #: the last collective thrust asked of the rotors (N), for the land detector
        self.last_collective_n = 0.0
        #: the attitude the last tick asked for (w, x, y, z), for NAV_CONTROLLER_OUTPUT
        self.desired_q_wxyz: Quat = (1.0, 0.0, 0.0, 0.0)
        self._spin_min = params.get("MOT_SPIN_MIN")
        self._gains = self._pack_gains()
        params.on_change(self._on_param)

    @property
    def spin_min(self) -> float:
        """``MOT_SPIN_MIN``: the least throttle the mixer gives a spinning rotor (0..1)."""
        return self._spin_min

    def _on_param(self, name: str, value: float) -> None:
        if name == "MOT_SPIN_MIN":
            self._spin_min = value
        self._gains = self._pack_gains()

    def _pack_gains(self) -> tuple[float, ...]:
        """The controllers' gains and limits in the C engine's layout (see :mod:`.engine`)."""
        pc, ac = self.position, self.attitude
        # The C tick takes one D-filter cut-off for the three rate PIDs and one for the three
        # velocity PIDs: say so here rather than let a different one go unseen.
        if len({p.d_filter_hz for p in ac.rate_pid}) != 1 or len({p.d_filter_hz for p in pc.vel_pid}) != 1:
            raise ValueError("the compiled cascade needs one D-filter cut-off per PID group (rate, velocity)")
        values = {"pos_xy_p": pc.pos_xy_p, "pos_z_p": pc.pos_z_p, "accel_xy_mps2": pc.accel_xy_mps2,
                  "accel_z_mps2": pc.accel_z_mps2, "speed_h_mps": pc.speed_h_mps, "speed_up_mps": pc.speed_up_mps,
                  "speed_dn_mps": pc.speed_dn_mps, "angle_max_rad": ac.angle_max_rad,
                  "ang_p_roll": ac.ang_p[0], "ang_p_pitch": ac.ang_p[1], "ang_p_yaw": ac.ang_p[2],
                  "rate_max_roll_radps": ac.rate_max_radps[0], "rate_max_pitch_radps": ac.rate_max_radps[1],
                  "rate_max_yaw_radps": ac.rate_max_radps[2], "rate_d_filter_hz": ac.rate_pid[0].d_filter_hz,
                  "vel_d_filter_hz": pc.vel_pid[0].d_filter_hz, "min_tilt_cos": MIN_TILT_COS,
                  "min_up_force_g": MIN_UP_FORCE_G, "mix_yaw_bisections": MIX_YAW_BISECTIONS}
        for group, pid in zip(("vel_n", "vel_e", "vel_d", "rate_roll", "rate_pitch", "rate_yaw"),
                              (*pc.vel_pid, *ac.rate_pid)):
            values.update({f"{group}_kp": pid.kp, f"{group}_ki": pid.ki, f"{group}_kd": pid.kd,
                           f"{group}_i_max": pid.i_max})
        return engine.pack_gains(values)

    def _pack_model(self, model: ControlModel) -> tuple[float, ...]:
        key = id(model)
        t = self._models.get(key)
        if t is None:
            t = (model.mass_kg, model.gravity_mps2, *[v for row in model.inertia_kgm2 for v in row],
                 model.rotor_max_thrust_n, *[v for row in model.alloc_inv for v in row], *model.rate_output_gain)
            self._models[key] = t
        return t

    # -- quiet flight (sitl.runtime.quiet): the state its C loop reads and hands back ------------
    @property
    def compiled(self) -> bool:
        """The compiled tick runs (:mod:`.engine`); quiet flight needs it."""
        return self._c_step is not None

    def quiet_layout(self, model: ControlModel) -> tuple[tuple[float, ...], list[float], tuple[float, ...],
                                                         tuple[float, ...]]:
        """The C loop's cascade block: gains (42) and PID states (24) in :mod:`.engine`'s layout, the
        model (28), and (saturated, last collective N, MOT_SPIN_MIN)."""
        return (self._gains, self._pid_state, self._pack_model(model),
                (1.0 if self.saturated else 0.0, self.last_collective_n, self._spin_min))

    def resume_after_quiet(self, pid_state: Sequence[float], saturated: bool, collective_n: float,
                           desired_q_wxyz: Quat) -> None:
        """Take back the C loop's cascade state."""
        self._pid_state = list(pid_state)
        self.saturated = saturated
        self.last_collective_n = collective_n
        self.desired_q_wxyz = desired_q_wxyz

    def reset(self) -> None:
        """Forget the integrators (on the ground, after an open-loop window, at arming)."""
        self.attitude.reset()
        self.position.reset()
        self._pid_state = [0.0] * 24

    def update(self, t: NavTarget, pos_ned_m: Vec3, vel_ned_mps: Vec3, q_wxyz: Quat, omega_frd_radps: Vec3,
               model: ControlModel, dt_s: float) -> tuple[float, float, float, float]:
        """Motor throttles (0..1) that fly ``t`` from the given state."""
        if self._c_step is not None:
            return self._update_c(t, pos_ned_m, vel_ned_mps, q_wxyz, omega_frd_radps, model, dt_s)
        g = model.gravity_mps2
        frozen = self.saturated
        if t.horizontal == ANGLE:
            roll, pitch = t.roll_pitch_rad
            q_des: Quat = quat_from_euler(roll, pitch, t.yaw_rad)
            tilt_cos = max(math.cos(roll) * math.cos(pitch), MIN_TILT_COS)
            if t.vertical == THRUST:
                collective = t.thrust_fraction * model.weight_n / tilt_cos
            else:
                ad = self.position.update(t, pos_ned_m, vel_ned_mps, dt_s, True, frozen)[2]
                collective = model.mass_kg * (g - ad) / tilt_cos
        else:
            accel = self.position.update(t, pos_ned_m, vel_ned_mps, dt_s, frozen, frozen)
            q_des, f = attitude_from_accel(accel, t.yaw_rad, g, self.attitude.angle_max_rad)
            collective = collective_thrust(f, q_wxyz, model.mass_kg)
        self.desired_q_wxyz = q_des
        rates = self.attitude.rate_target(q_wxyz, q_des, t.yaw_rate_radps)
        torque = self.attitude.torque(rates, omega_frd_radps, model, dt_s, frozen)
        throttles, self.saturated = mix(collective, torque, model, self._spin_min)
        self.last_collective_n = collective
        return throttles

    def _update_c(self, t: NavTarget, pos: Vec3, vel: Vec3, q: Quat, omega: Vec3, model: ControlModel,
                  dt_s: float) -> tuple[float, float, float, float]:
        nan = engine.NAN
        target = (engine.HORIZONTAL[t.horizontal], engine.vertical_code(t.vertical), *t.pos_ned_m, *t.vel_ned_mps,
                  t.roll_pitch_rad[0], t.roll_pitch_rad[1], t.thrust_fraction, t.yaw_rad, t.yaw_rate_radps,
                  nan if t.speed_h_mps is None else t.speed_h_mps, nan if t.speed_up_mps is None else t.speed_up_mps,
                  nan if t.speed_dn_mps is None else t.speed_dn_mps)
        assert self._c_step is not None  # update() calls this only with the compiled tick
        r = self._c_step(target, (*pos, *vel, *q, *omega), self._gains, self._pid_state, self._pack_model(model),
                         dt_s, self.saturated, self._spin_min)
        self.saturated = r[4]
        self.last_collective_n = r[5]
        self.desired_q_wxyz = (r[6], r[7], r[8], r[9])
        self._pid_state = list(r[10:])
        return (r[0], r[1], r[2], r[3])
