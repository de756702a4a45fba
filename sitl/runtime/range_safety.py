"""Range safety before ignition: where the rocket would land if fired now, and whether that may go.

The prediction starts from what the autopilot believes (its estimated state), not
from the truth: the separation the launch would make from that state
(:func:`sitl.physics.launch_physics.separate`, the same physics the launch then
uses), then the flights of :mod:`sitl.physics.impact_prediction` in the wind the
vehicle measures where it is (what the WIND message reports), with the
uncertainties the launcher's parameters give.  A motor-driven rocket's tube phase
(a tenth of a second in which the vehicle's answer to the tube's load decides
where the tube points at the exit) is flown instead in a copy of the simulation,
autopilot and all, from the truth; the flight after the exit is predicted as for
the others.  The uncertainties:

``LNCH_PRED_WSD``  1σ of the wind along the flight (m/s, each horizontal axis);
``LNCH_PRED_VSD``  1σ of the rocket's speed off the launcher (% of it);
``LNCH_PRED_PSD``  1σ of the launcher's pointing (deg, each axis across the tube).

With ``LNCH_RANGE_CHK`` 1 a launch (the command, the mission item, the servo or
relay trigger) is refused, before anything fires, when the 95 % ellipse leaves
the horizontal fence (the circle ``FENCE_RADIUS`` around home and the uploaded
inclusion zones, as ``FENCE_TYPE`` declares them, whether or not ``FENCE_ENABLE``
is on: the range is the range), enters an exclusion zone, or when the wind is
above ``LNCH_WIND_MAX`` (0: no limit).  Without a prediction (a motor that cannot
push its rocket out of the tube) the check refuses, since it cannot be made.
"""

from __future__ import annotations

import math
from typing import Callable

from sitl.autopilot.fence import Fence
from sitl.core.frames import Vec3
from sitl.core.params import ParamStore
from sitl.physics.impact_prediction import (
    ImpactPrediction,
    LaunchUncertainty,
    ballistic_lander,
    powered_lander,
    predict_impact,
)
from sitl.physics.launch_physics import LaunchSettings, Refusal, separate
from sitl.physics.model import VehicleState
from sitl.physics.recoil import get as recoil_model
from sitl.physics.recoil import tube as tube_model
from sitl.physics.recoil.recoil_common import split_bodies
from sitl.physics.rocket_ballistic import RocketState
from sitl.physics.vehicle_params import VehicleParams

#: Points on the ellipse's boundary checked against the fence (7.5° apart).
OUTLINE_POINTS = 48


def uncertainty(params: ParamStore) -> LaunchUncertainty:
    """The prediction's 1σ inputs from the LNCH_PRED_* parameters."""
    return LaunchUncertainty(params.get("LNCH_PRED_WSD"), 0.01 * params.get("LNCH_PRED_VSD"),
                             math.radians(params.get("LNCH_PRED_PSD")))


def departure(state: VehicleState, speed_mps: float, settings: LaunchSettings, vehicle: VehicleParams,
              dt_us: int) -> tuple[RocketState, Vec3] | None:
    """The rocket's state as it would leave a vehicle in ``state``, and the launcher's velocity then
    (NED); None when the launch model would refuse it (e.g. below the thesis model's minimum)."""
    model = recoil_model(settings.model)
    if model is None or model.check(speed_mps, settings, state, vehicle) is not None:
        return None
    sep = separate(state, speed_mps, settings, vehicle, dt_us)
    return sep.rocket, split_bodies(state, vehicle).rocket_vel_ned_mps


#: How a motor-driven rocket leaves the tube: its state at the muzzle, the muzzle's velocity (NED) and
#: the exit's time after ignition (s).
TubeExit = tuple[RocketState, Vec3, float]


def predict(state: VehicleState, speed_mps: float | None, settings: LaunchSettings, vehicle: VehicleParams,
            dt_us: int, wind_ned_mps: Vec3, unc: LaunchUncertainty,
            tube_exit: Callable[[], TubeExit | None] | None = None) -> ImpactPrediction | None:
    """The predicted impact of a rocket fired now (see the module docstring): at ``speed_mps`` by an
    impulsive launch, or by its motor out of the tube (``speed_mps`` None or the ``tube`` model), from
    where ``tube_exit()`` says it leaves (the simulation flies the tube phase in a copy of itself)."""
    r = vehicle.rocket
    if speed_mps is None or settings.model == "tube":
        exit_ = tube_exit() if r.motor is not None and tube_exit is not None else None
        if exit_ is None:
            return None
        rocket, launcher_vel, t_exit = exit_
        return predict_impact(rocket, launcher_vel, wind_ned_mps, unc,
                              powered_lander(tube_model.body_of(vehicle), vehicle.gravity_mps2, t_exit))
    if not math.isfinite(speed_mps) or speed_mps <= 0.0:
        return None
    dep = departure(state, speed_mps, settings, vehicle, dt_us)
    if dep is None:
        return None
    rocket, launcher_vel = dep
    return predict_impact(rocket, launcher_vel, wind_ned_mps, unc,
                          ballistic_lander(r.mass_kg, r.drag_area_m2, vehicle.air_density_kgm3, vehicle.gravity_mps2))


def fence_margin_m(prediction: ImpactPrediction, fence: Fence, home_ned_m: Vec3) -> tuple[float, str] | None:
    """The least signed distance (m, positive inside) of the ellipse to the horizontal fence, and what it
    is measured to ("the fence" or "an exclusion zone"); None when there is no horizontal fence."""
    worst: tuple[float, str] | None = None
    for n, e in [prediction.impact_ne_m] + prediction.outline(OUTLINE_POINTS):
        m = fence.horizontal_margin_m(n, e, home_ned_m)
        if m is not None and (worst is None or m[0] < worst[0]):
            worst = m
    return worst


def refusal(prediction: ImpactPrediction | None, wind_ned_mps: Vec3, fence: Fence, home_ned_m: Vec3,
            params: ParamStore) -> Refusal | None:
    """Why range safety refuses the launch now (None: it may go).  The refusals are not "temporary"
    (COMMAND_ACK DENIED, not TEMPORARILY_REJECTED): the same launch sent again is refused again
    until the wind drops or the vehicle moves or turns."""
    wind_max = params.get("LNCH_WIND_MAX")
    wind = math.hypot(wind_ned_mps[0], wind_ned_mps[1])
    if wind_max > 0.0 and wind > wind_max:
        return Refusal("range_wind", f"wind {wind:.1f} m/s is above LNCH_WIND_MAX {wind_max:g} m/s", False)
    if prediction is None:
        return Refusal("range_unknown", "no impact prediction for this launch (LNCH_RANGE_CHK needs one)", False)
    margin = fence_margin_m(prediction, fence, home_ned_m)
    if margin is not None and margin[0] < 0.0:
        verb = "leaves the fence" if margin[1] == "the fence" else "is in an exclusion zone"
        return Refusal("range_fence", f"impact ellipse {verb} by {-margin[0]:.0f} m", False)
    return None
