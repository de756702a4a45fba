"""The launcher's parameters: the recoil model a launch uses unless its command says otherwise.

The vehicle file gives the launcher's settings; they are also parameters
(``LNCH_RECOIL``, ``LNCH_RECOIL_FRAC``, ``LNCH_PULSE``, ``LNCH_WINDOW``), so a
ground station can change them between launches, and their defaults are the
vehicle file's values.  A launch command's param2-5 override them for one
launch (see :func:`sitl.autopilot.launch_sequence.launch_overrides`).

The launcher is also wired as a real one would be: to a servo output
(``LNCH_SERVO_CH``, default SERVO9; DO_SET_SERVO from a ground station or a
mission) and, if chosen, a relay (``LNCH_RELAY``).  The output crossing
``LNCH_SERVO_PWM`` upwards, or the relay switching on, fires a launch at
``LNCH_VEL`` with the launcher's settings.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

from sitl.core.params import INT8, INT16, ParamDef, ParamStore
from sitl.physics import recoil
from sitl.physics.launch_physics import LaunchSettings, Refusal, resolve_settings
from sitl.physics.vehicle_params import LauncherParams


def launcher_params(launcher: LauncherParams) -> tuple[ParamDef, ...]:
    """The LNCH_* declarations, with ``launcher``'s values as their defaults."""
    codes = ", ".join(f"{m.code} {m.name}" for m in recoil.MODELS)
    lo, hi = min(m.code for m in recoil.MODELS), max(m.code for m in recoil.MODELS)
    return (
        ParamDef("LNCH_RECOIL", recoil.code_of(launcher.recoil_model), lo, hi, "",
                 f"Recoil model of a launch whose command gives none: {codes}", ptype=INT8),
        ParamDef("LNCH_RECOIL_FRAC", launcher.recoil_fraction, min(1e-4, launcher.recoil_fraction), 1.0, "",
                 "Share of the rocket's momentum pushed off the launcher (1: a gun; momentum model)"),
        ParamDef("LNCH_PULSE", launcher.pulse_duration_s, 0.0, 5.0, "s",
                 "Duration of the launcher's push (0: an impulse; momentum model)"),
        ParamDef("LNCH_WINDOW", launcher.thesis_window_s, 0.0, 600.0, "s",
                 "Open-loop window after the launch (thesis model)"),
        ParamDef("LNCH_VEL", launcher.default_velocity_mps, 1.0, 500.0, "m/s",
                 "Rocket velocity of a launch fired from the servo output or the relay"),
        ParamDef("LNCH_SERVO_CH", 9, 0, 16, "", "Servo output that fires the launcher (0: none)", ptype=INT8),
        ParamDef("LNCH_SERVO_PWM", 1800, 1600, 2200, "PWM", "The servo output fires at or above this value",
                 ptype=INT16),
        ParamDef("LNCH_RELAY", -1, -1, 5, "", "Relay that fires the launcher when switched on (-1: none)",
                 ptype=INT8),
        # Range safety (sitl/runtime/range_safety.py): the impact prediction's uncertainties and the check.
        ParamDef("LNCH_RANGE_CHK", 0, 0, 1, "", "Refuse a launch whose impact ellipse leaves the fence (1: on)",
                 ptype=INT8),
        ParamDef("LNCH_WIND_MAX", 0.0, 0.0, 50.0, "m/s", "Range check: refuse a launch above this wind (0: no limit)"),
        ParamDef("LNCH_PRED_WSD", 1.0, 0.0, 20.0, "m/s", "Impact prediction: 1-sigma wind uncertainty"),
        ParamDef("LNCH_PRED_VSD", 2.0, 0.0, 50.0, "%", "Impact prediction: 1-sigma rocket speed uncertainty"),
        ParamDef("LNCH_PRED_PSD", 1.0, 0.0, 30.0, "deg", "Impact prediction: 1-sigma pointing uncertainty"),
    )


class Launcher:
    """The launcher's parameter store and the settings it gives a launch."""

    def __init__(self, launcher: LauncherParams) -> None:
        self._base = launcher
        self.params = ParamStore(launcher_params(launcher))
        self._armed_trigger = False
        self._wiring = (0, 0.0, -1)
        self.params.on_change(lambda _n, _v: self._rewire())
        self._rewire()

    def _rewire(self) -> None:
        # The trigger is checked at every control tick: keep its three numbers at hand.
        p = self.params
        self._wiring = (p.get_int("LNCH_SERVO_CH"), p.get("LNCH_SERVO_PWM"), p.get_int("LNCH_RELAY"))

    def reset(self) -> None:
        """Forget the trigger's last state (a scenario reset)."""
        self._armed_trigger = False

    def _on(self, servo_us: Sequence[int], relays: Sequence[bool]) -> bool:
        """The launcher's servo output or relay is on now."""
        ch, pwm, relay = self._wiring
        return (0 < ch <= len(servo_us) and servo_us[ch - 1] >= pwm) or (0 <= relay < len(relays) and relays[relay])

    def triggered(self, servo_us: Sequence[int], relays: Sequence[bool]) -> bool:
        """True once each time the launcher's servo output or relay turns on (a rising edge)."""
        on = self._on(servo_us, relays)
        fire = on and not self._armed_trigger
        self._armed_trigger = on
        return fire

    def quiet(self, servo_us: Sequence[int], relays: Sequence[bool]) -> bool:
        """True when :meth:`triggered` would return False and change nothing (the output is as it was)."""
        return self._on(servo_us, relays) == self._armed_trigger

    @property
    def velocity_mps(self) -> float:
        """The velocity of a launch fired from an output (LNCH_VEL)."""
        return self.params.get("LNCH_VEL")

    def defaults(self) -> LauncherParams:
        """The vehicle's launcher with the current LNCH_* values."""
        p = self.params
        model = recoil.by_code(p.get_int("LNCH_RECOIL"))
        return replace(self._base, recoil_model=model.name if model is not None else self._base.recoil_model,
                       recoil_fraction=p.get("LNCH_RECOIL_FRAC"), pulse_duration_s=p.get("LNCH_PULSE"),
                       thesis_window_s=p.get("LNCH_WINDOW"))

    def settings(self, model: str | None = None, recoil_fraction: float | None = None,
                 pulse_duration_s: float | None = None,
                 thesis_window_s: float | None = None) -> LaunchSettings | Refusal:
        """The settings for one launch: the defaults with the command's overrides, checked."""
        return resolve_settings(self.defaults(), model, recoil_fraction, pulse_duration_s, thesis_window_s)
