"""The world around the vehicle, and the faults a test engineer injects: ArduPilot's SIM_* parameters.

Each parameter keeps ArduPilot SITL's name, unit and meaning (``libraries/SITL/SITL.cpp``),
so a ``.parm`` file written for ArduPilot carries over:

* wind: ``SIM_WIND_SPD``, ``SIM_WIND_DIR`` (where it comes from), ``SIM_WIND_DIR_Z``,
  the profile ``SIM_WIND_T`` / ``_T_ALT`` / ``_T_COEF``, turbulence ``SIM_WIND_TURB``
  (here the Dryden model of :mod:`sitl.physics.wind`, the horizontal intensity in m/s);
* a discrete 1 − cosine gust, a set of our own: ``SIM_GUST_SPD``, ``SIM_GUST_DIR``,
  and ``SIM_GUST_TIME`` (ms), which, as ArduPilot's shove, fires the gust when it
  is set and goes back to 0 when the gust is over;
* pushes: ``SIM_SHOVE_X/Y/Z`` (body acceleration, m/s²) for ``SIM_SHOVE_TIME`` ms
  and ``SIM_TWIST_X/Y/Z`` (body angular acceleration, rad/s²) for
  ``SIM_TWIST_TIME`` ms, each fired by setting its time and reset to 0 after;
* motors: ``SIM_ENGINE_FAIL`` (a bitmask in ArduCopter's motor numbering) and
  ``SIM_ENGINE_MUL`` (their throttle is multiplied by it, as ArduPilot scales the
  PWM: 0 a dead motor, 0.8 a weak one);
* the battery: ``SIM_BATT_VOLTAGE``, its full-charge voltage (the pack's curve is
  scaled to it).

Pure apart from the random generator, which the simulation owns and seeds.
"""

from __future__ import annotations

import math
from typing import Any

from sitl.autopilot.outputs import ARDUCOPTER_TO_ROTOR
from sitl.core.frames import Vec3
from sitl.core.params import INT8, INT32, ParamDef, ParamStore
from sitl.physics import wind as wind_model
from sitl.physics.model import ExternalWrench
from sitl.physics.vehicle_params import VehicleParams
from sitl.physics.rocket_ballistic import wind_at

#: Turbulence is advanced this often (its correlation times are seconds).
TURBULENCE_PERIOD_US = 10_000
FULL_CELL_V = 4.2


def world_params(vehicle: VehicleParams) -> tuple[ParamDef, ...]:
    """The SIM_* declarations of the world and the faults (the battery's default from the vehicle)."""
    full_v = vehicle.battery.cells * FULL_CELL_V
    return (
        ParamDef("SIM_WIND_SPD", 0.0, 0.0, 100.0, "m/s", "Steady wind speed"),
        ParamDef("SIM_WIND_DIR", 180.0, -360.0, 360.0, "deg", "Direction the wind comes from (true)"),
        ParamDef("SIM_WIND_DIR_Z", 0.0, -90.0, 90.0, "deg", "Wind elevation angle (90: a pure updraft)"),
        ParamDef("SIM_WIND_TURB", 0.0, 0.0, 20.0, "m/s", "Turbulence intensity, horizontal (Dryden model)"),
        ParamDef("SIM_WIND_T", 0, 0, 2, "", "Wind profile: 0 square law below SIM_WIND_T_ALT, 1 none, 2 linear",
                 ptype=INT8),
        ParamDef("SIM_WIND_T_ALT", 60.0, 1.0, 10000.0, "m", "Reference height of the wind profile"),
        ParamDef("SIM_WIND_T_COEF", 0.01, -1.0, 1.0, "1/m", "Linear profile: fraction gained per metre"),
        ParamDef("SIM_GUST_SPD", 0.0, 0.0, 50.0, "m/s", "Peak speed of the 1-cosine gust"),
        ParamDef("SIM_GUST_DIR", 0.0, -360.0, 360.0, "deg", "Direction the gust comes from (true)"),
        ParamDef("SIM_GUST_TIME", 0, 0, 60000, "ms", "Set: a gust of this duration starts now (back to 0 after)",
                 ptype=INT32),
        ParamDef("SIM_SHOVE_X", 0.0, -100.0, 100.0, "m/s/s", "Shove: body X acceleration"),
        ParamDef("SIM_SHOVE_Y", 0.0, -100.0, 100.0, "m/s/s", "Shove: body Y acceleration"),
        ParamDef("SIM_SHOVE_Z", 0.0, -100.0, 100.0, "m/s/s", "Shove: body Z acceleration"),
        ParamDef("SIM_SHOVE_TIME", 0, 0, 60000, "ms", "Set: shove for this long from now (back to 0 after)",
                 ptype=INT32),
        ParamDef("SIM_TWIST_X", 0.0, -100.0, 100.0, "rad/s/s", "Twist: body roll acceleration"),
        ParamDef("SIM_TWIST_Y", 0.0, -100.0, 100.0, "rad/s/s", "Twist: body pitch acceleration"),
        ParamDef("SIM_TWIST_Z", 0.0, -100.0, 100.0, "rad/s/s", "Twist: body yaw acceleration"),
        ParamDef("SIM_TWIST_TIME", 0, 0, 60000, "ms", "Set: twist for this long from now (back to 0 after)",
                 ptype=INT32),
        ParamDef("SIM_ENGINE_FAIL", 0, 0, 15, "", "Failed motors (bitmask, ArduCopter order: 1 motor 1, ...)",
                 ptype=INT32),
        ParamDef("SIM_ENGINE_MUL", 0.0, 0.0, 1.0, "", "Throttle multiplier of the failed motors (0: dead)"),
        ParamDef("SIM_BATT_VOLTAGE", full_v, 1.0, 100.0, "V", "Full-charge voltage of the simulated battery"),
    )


class World:
    """Wind, gusts, pushes and motor faults at the simulation's time (see the module docstring)."""

    def __init__(self, params: ParamStore, vehicle: VehicleParams, rng: Any) -> None:
        self.params = params
        self.vehicle = vehicle
        self.rng = rng
        self._full_v = vehicle.battery.cells * FULL_CELL_V
        self._turb: Vec3 = (0.0, 0.0, 0.0)
        self._turb_started = False
        self._next_turb_us = 0
        self._next_wind_us = 0
        self._events: dict[str, int] = {}  # "gust" / "shove" / "twist" → start time (µs)
        self._pending: set[str] = set()
        self._steady: Vec3 = (0.0, 0.0, 0.0)
        self.wind_ned_mps: Vec3 = vehicle.aero.wind_ned_mps
        params.on_change(self._on_param)
        self._reload()

    def _on_param(self, name: str, value: float) -> None:
        for kind in ("GUST", "SHOVE", "TWIST"):
            if name == f"SIM_{kind}_TIME" and value > 0:
                self._pending.add(kind.lower())  # fired at the next step, on the simulation's time
        self._reload()

    def _reload(self) -> None:
        p = self.params
        self._steady = wind_model.wind_vector_ned(p.get("SIM_WIND_SPD"), p.get("SIM_WIND_DIR"),
                                                  p.get("SIM_WIND_DIR_Z"))
        self._turb_sigma = p.get("SIM_WIND_TURB")
        self._profile = (p.get_int("SIM_WIND_T"), p.get("SIM_WIND_T_ALT"), p.get("SIM_WIND_T_COEF"))
        self._next_wind_us = 0  # a change takes effect at the next step
        if self._turb_sigma == 0.0:
            self._turb = (0.0, 0.0, 0.0)
            self._turb_started = False
        mask = p.get_int("SIM_ENGINE_FAIL")
        self._failed = tuple(ARDUCOPTER_TO_ROTOR[n] for n in range(4) if mask & (1 << n))
        #: some motor is failed (SIM_ENGINE_FAIL): :meth:`throttles` changes the commands
        self.faulty = bool(self._failed)
        self._engine_mul = p.get("SIM_ENGINE_MUL")
        self.battery_scale = p.get("SIM_BATT_VOLTAGE") / self._full_v
        self._update_flags()

    def reset(self) -> None:
        """A scenario reset: a fresh turbulence state, no gust or push under way, and no memory of
        the last wind (until the next step samples it: the vehicle file's, as at the start)."""
        self.wind_ned_mps = self.vehicle.aero.wind_ned_mps
        self._turb = (0.0, 0.0, 0.0)
        self._turb_started = False
        self._next_turb_us = self._next_wind_us = 0
        self._events.clear()
        self._update_flags()

    def _update_flags(self) -> None:
        #: nothing moves the air (the wind is the vehicle file's constant one): the step can skip it
        self.calm = (self._steady == (0.0, 0.0, 0.0) and self._turb_sigma == 0.0
                     and not ({"gust"} & (self._pending | self._events.keys())))
        if self.calm:
            self.wind_ned_mps = self.vehicle.aero.wind_ned_mps
        #: a shove or a twist is pending or under way
        self.pushing = bool({"shove", "twist"} & (self._pending | self._events.keys()))

    def _active(self, kind: str, t_us: int) -> bool:
        """Whether the timed event ``kind`` is under way at ``t_us`` (starting pending ones, ending old ones)."""
        if kind in self._pending:
            self._pending.discard(kind)
            self._events[kind] = t_us
        start = self._events.get(kind)
        if start is None:
            return False
        name = f"SIM_{kind.upper()}_TIME"
        if t_us - start < self.params.get(name) * 1000:
            return True
        del self._events[kind]
        self.params.set(name, 0)  # ArduPilot sets the time back to 0 when it is over
        self._update_flags()
        return False

    def update(self, t_us: int, altitude_m: float, airspeed_mps: float) -> Vec3:
        """The wind (NED, m/s) at ``t_us`` at the vehicle's height, advancing the turbulence.

        The air is sampled every ``TURBULENCE_PERIOD_US`` (100 Hz; its changes take
        seconds) and held in between, except while a gust blows.
        """
        if t_us < self._next_wind_us and "gust" not in self._events and not self._pending:
            return self.wind_ned_mps
        self._next_wind_us = t_us + TURBULENCE_PERIOD_US
        p = self.params
        w = self.steady_wind(altitude_m)
        if self._turb_sigma > 0.0:
            if t_us >= self._next_turb_us:
                self._next_turb_us = t_us + TURBULENCE_PERIOD_US
                scales = wind_model.dryden_scales(altitude_m, self._turb_sigma)
                n = self.rng.standard_normal(3)
                if not self._turb_started:
                    # Start in the stationary distribution, not from calm (which would take
                    # a correlation time, tens of seconds at 50 m, to build up).
                    self._turb_started = True
                    self._turb = wind_model.dryden_start(scales, (float(n[0]), float(n[1]), float(n[2])))
                else:
                    self._turb = wind_model.dryden_step(self._turb, TURBULENCE_PERIOD_US * 1e-6, airspeed_mps,
                                                        scales, (float(n[0]), float(n[1]), float(n[2])))
            w = (w[0] + self._turb[0], w[1] + self._turb[1], w[2] + self._turb[2])
        if "gust" in self._pending or "gust" in self._events:
            if self._active("gust", t_us):
                speed = wind_model.gust_speed_mps((t_us - self._events["gust"]) * 1e-6, p.get("SIM_GUST_SPD"),
                                                  p.get("SIM_GUST_TIME") * 1e-3)
                g = wind_model.wind_vector_ned(speed, p.get("SIM_GUST_DIR"))
                w = (w[0] + g[0], w[1] + g[1], w[2] + g[2])
        self.wind_ned_mps = w
        return w

    def wind_held_until_us(self) -> int | None:
        """Until when (simulated µs, exclusive) :meth:`update` returns :attr:`wind_ned_mps` unchanged
        (None: it may change at every step, a gust blowing or about to)."""
        if "gust" in self._events or self._pending:
            return None
        return self._next_wind_us

    def wind_profile(self) -> tuple[Vec3, Vec3, int, float, float]:
        """The steady wind over height (see :data:`sitl.physics.rocket_ballistic.WindProfile`)."""
        kind, ref_alt_m, coef = self._profile
        return self.vehicle.aero.wind_ned_mps, self._steady, kind, ref_alt_m, coef

    def steady_wind(self, altitude_m: float) -> Vec3:
        """The steady wind (no turbulence or gust; NED, m/s) at a height: what carries the rocket,
        which flies too far and too fast for the vehicle's turbulence to apply to it."""
        return wind_at(self.wind_profile(), altitude_m)

    def throttles(self, throttle: tuple[float, ...]) -> tuple[float, ...]:
        """The motors' throttles after SIM_ENGINE_FAIL / SIM_ENGINE_MUL (see :attr:`faulty`)."""
        if not self.faulty:
            return throttle
        t = list(throttle)
        for i in self._failed:
            t[i] *= self._engine_mul
        return tuple(t)

    def push(self, t_us: int, mass_kg: float, inertia_kgm2: Any) -> ExternalWrench | None:
        """The shove and twist under way (body frame), or None."""
        if not self.pushing:
            return None
        p = self.params
        f: Vec3 = (0.0, 0.0, 0.0)
        tau: Vec3 = (0.0, 0.0, 0.0)
        if self._active("shove", t_us):
            f = (mass_kg * p.get("SIM_SHOVE_X"), mass_kg * p.get("SIM_SHOVE_Y"), mass_kg * p.get("SIM_SHOVE_Z"))
        if self._active("twist", t_us):
            a = (p.get("SIM_TWIST_X"), p.get("SIM_TWIST_Y"), p.get("SIM_TWIST_Z"))
            tau = tuple(sum(inertia_kgm2[i][k] * a[k] for k in range(3)) for i in range(3))
        if f == (0.0, 0.0, 0.0) and tau == (0.0, 0.0, 0.0):
            return None
        return ExternalWrench(f, tau)

    def wind_report(self) -> tuple[float, float, float]:
        """(direction the wind comes from, deg 0..360; horizontal speed m/s; vertical speed m/s, up +)."""
        w = self.wind_ned_mps
        speed = math.hypot(w[0], w[1])
        direction = math.degrees(math.atan2(-w[1], -w[0])) % 360.0 if speed > 0 else 0.0
        return direction, speed, -w[2]

