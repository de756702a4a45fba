"""The launch: checks common to every recoil model, and the dispatch to the model.

At launch the rocket's mass leaves the vehicle: the state, which followed the
centre of mass of quadcopter + rocket, now follows the quadcopter's own centre
of mass, and the rocket becomes a separate body.  How the quadcopter recoils is
the recoil model's (one module each in :mod:`sitl.physics.recoil`); this module
holds what they share: the settings with their per-launch overrides, the
checks of the request itself, the physical interlocks, and :func:`separate`.
"""

from __future__ import annotations

import math

from sitl.physics import recoil
from sitl.physics.model import VehicleState
from sitl.physics.vehicle_params import LauncherParams, VehicleParams
from sitl.physics.recoil.recoil_common import LaunchSettings, RecoilForce, Refusal, Separation

__all__ = ["LaunchSettings", "RecoilForce", "Refusal", "Separation", "MAX_LAUNCH_SPEED_MPS",
           "resolve_settings", "check_launch_request", "check_launch", "separate"]

#: The launcher's rating: faster than this is not a launch a 1 kg hobby rocket can make
#: (and the physics would be asked to integrate nonsense).
MAX_LAUNCH_SPEED_MPS = 500.0


def resolve_settings(launcher: LauncherParams, model: str | None = None,
                     recoil_fraction: float | None = None, pulse_duration_s: float | None = None,
                     thesis_window_s: float | None = None) -> LaunchSettings | Refusal:
    """Vehicle defaults with per-launch overrides (None keeps the default), checked."""
    s = LaunchSettings(
        model if model is not None else launcher.recoil_model,
        launcher.recoil_fraction if recoil_fraction is None else recoil_fraction,
        launcher.pulse_duration_s if pulse_duration_s is None else pulse_duration_s,
        launcher.thesis_window_s if thesis_window_s is None else thesis_window_s,
    )
    if recoil.get(s.model) is None:
        return Refusal("bad_setting", f"unknown recoil model {s.model!r} "
                                      f"(known: {', '.join(recoil.names())})", False)
    if not (math.isfinite(s.recoil_fraction) and 0.0 < s.recoil_fraction <= 1.0):
        return Refusal("bad_setting", f"recoil fraction must be in (0, 1], got {s.recoil_fraction}", False)
    if not (math.isfinite(s.pulse_duration_s) and 0.0 <= s.pulse_duration_s <= 5.0):
        return Refusal("bad_setting", f"pulse duration must be 0..5 s, got {s.pulse_duration_s}", False)
    if not (math.isfinite(s.thesis_window_s) and 0.0 <= s.thesis_window_s <= 600.0):
        return Refusal("bad_setting", f"open-loop window must be 0..600 s, got {s.thesis_window_s}", False)
    return s


def check_launch_request(rocket_speed_mps: float | None, rocket_loaded: bool) -> Refusal | None:
    """What is wrong with the request itself, whatever the vehicle's state (None: nothing).

    ``rocket_speed_mps`` None: the motor fires (the velocity is the tube's result, not an input).
    """
    if rocket_speed_mps is None:
        return None if rocket_loaded else Refusal("no_rocket", "no rocket loaded (reset the scenario to reload)",
                                                  False)
    if not math.isfinite(rocket_speed_mps):
        return Refusal("not_finite", f"launch velocity must be a finite number, got {rocket_speed_mps}", False)
    if rocket_speed_mps <= 0.0:
        return Refusal("not_positive", f"launch velocity must be positive, got {rocket_speed_mps:g} m/s", False)
    if rocket_speed_mps > MAX_LAUNCH_SPEED_MPS:
        return Refusal("too_fast", f"launch velocity {rocket_speed_mps:g} m/s is above the launcher's "
                                   f"{MAX_LAUNCH_SPEED_MPS:g} m/s", False)
    if not rocket_loaded:
        return Refusal("no_rocket", "no rocket loaded (reset the scenario to reload)", False)
    return None


def check_launch(rocket_speed_mps: float | None, settings: LaunchSettings, state: VehicleState,
                 rocket_loaded: bool, armed: bool, params: VehicleParams) -> Refusal | None:
    """The physical interlocks and the model's own check; None when the launch can go ahead."""
    refusal = check_launch_request(rocket_speed_mps, rocket_loaded)
    if refusal is not None:
        return refusal
    if not armed:
        return Refusal("disarmed", "vehicle is disarmed", True)
    if state.landed:
        return Refusal("on_ground", "vehicle is on the ground", True)
    model = recoil.get(settings.model)
    if model is None:
        return Refusal("bad_setting", f"unknown recoil model {settings.model!r}", False)
    return model.check(rocket_speed_mps, settings, state, params)


def separate(state: VehicleState, rocket_speed_mps: float | None, settings: LaunchSettings,
             params: VehicleParams, dt_us: int) -> Separation:
    """Separate the rocket from a vehicle in ``state`` (the checks have passed)."""
    model = recoil.get(settings.model)
    if model is None:
        raise ValueError(f"unknown recoil model {settings.model!r}")  # check_launch refuses it first
    return model.separate(state, rocket_speed_mps, settings, params, dt_us)


def cato_separation(state: VehicleState, impulse_ns: float, params: VehicleParams, dt_us: int) -> Separation:
    """A CATO: the motor bursts in the launcher.  The rocket's mass leaves as debris and the airframe
    takes ``impulse_ns`` (N·s) backwards along the launcher's axis at its mount, as an impulsive
    momentum exchange does (:mod:`.recoil.momentum` with the whole exchange on the launcher; the
    "rocket" of the returned separation is the debris, which nobody flies)."""
    m_q, m_r = params.quad_mass_kg, params.rocket.mass_kg
    # The momentum model's impulse j = v m_r m_q / (m_q + m_r) with a recoil fraction of 1.
    speed = max(impulse_ns, 1e-9) * (m_q + m_r) / (m_r * m_q)
    return separate(state, speed, LaunchSettings("momentum", 1.0, 0.0, 0.0), params, dt_us)
