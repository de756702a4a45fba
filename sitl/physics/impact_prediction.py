"""Where a rocket fired now would land, and how sure that is: a sigma-point batch of coasts.

The rocket's flight after it leaves the launcher is the ballistic coast of
:mod:`.rocket_ballistic` (gravity and drag in a wind).  What is not known
exactly when the autopilot asks:

* the **wind** along the flight (the one measured at the vehicle, held at every
  height; the rocket flies through others): ``wind_sd_mps`` per horizontal axis;
* the rocket's **speed** off the launcher: ``speed_sd_frac`` of it;
* the launcher's **pointing**: ``pointing_sd_rad`` about each of the two axes
  across the tube.

These five inputs are propagated by central differences (a sigma-point
transform, as a divided-difference filter does): the nominal flight and one pair
at ±1σ of each input, eleven flights in all: for a ballistic rocket each one call
of the compiled coast where it is built (0.2 ms for the eleven), for a
motor-driven one the powered flight of :mod:`.rocket_flight` from the tube's
exit at a coarse step (about 50 ms for the eleven).  The impact's mean and 2×2 covariance (north, east) follow;
the ellipse reported is the region holding :data:`ELLIPSE_PROBABILITY` of a
Gaussian with that covariance (2.45σ on each principal axis, the 2-D analogue
of "2σ": a 1-D 2σ interval holds 95.4 %, the 2-D 2σ ellipse only 86.5 %).

Frames: NED metres from home, the ground at down = 0.  Pure: no state, no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from sitl.core.frames import Vec3, across
from sitl.physics.rocket_ballistic import RocketState, WindProfile, coast
from sitl.physics.rocket_flight import RocketBody, free_step

#: The probability the reported ellipse holds (of a Gaussian with the predicted covariance).
ELLIPSE_PROBABILITY = 0.95
#: Its Mahalanobis radius: P(chi2 with 2 degrees of freedom <= k^2) = p  <=>  k^2 = -2 ln(1 - p).
ELLIPSE_SCALE = math.sqrt(-2.0 * math.log(1.0 - ELLIPSE_PROBABILITY))
#: The coasts' step (s) and the longest flight followed (s).  RK4 on a smooth arc: at 0.02 s a 60 m/s
#: launch's impact is within 0.2 mm of a 5 ms step's, at a third of the cost (19 µs a coast).
COAST_DT_S = 0.02
COAST_MAX_S = 300.0


@dataclass(frozen=True, slots=True)
class LaunchUncertainty:
    """One standard deviation of each uncertain input (see the module docstring)."""

    wind_sd_mps: float
    speed_sd_frac: float
    pointing_sd_rad: float


@dataclass(frozen=True, slots=True)
class LaunchError:
    """How one launch leaves differently from the nominal: its speed's factor and the pointing
    errors (rad) up (``pitch``, toward the body's up across the tube) and right (``yaw``)."""

    speed_factor: float = 1.0
    pitch_rad: float = 0.0
    yaw_rad: float = 0.0


@dataclass(frozen=True, slots=True)
class ImpactPrediction:
    """The predicted impact: mean (NE, m from home), covariance (m²), the flight's duration (s)."""

    impact_ne_m: tuple[float, float]
    cov_nn_m2: float
    cov_ne_m2: float
    cov_ee_m2: float
    time_of_flight_s: float

    def axes_m(self) -> tuple[float, float, float]:
        """The ellipse's semi-major and semi-minor axes (m) and the major axis's bearing (deg from
        north, 0..180)."""
        a, b, c = self.cov_nn_m2, self.cov_ne_m2, self.cov_ee_m2
        mid, half = 0.5 * (a + c), math.sqrt(max(0.0, 0.25 * (a - c) ** 2 + b * b))
        l1, l2 = mid + half, max(0.0, mid - half)
        bearing = math.degrees(0.5 * math.atan2(2.0 * b, a - c)) % 180.0
        return ELLIPSE_SCALE * math.sqrt(l1), ELLIPSE_SCALE * math.sqrt(l2), bearing

    def outline(self, n: int = 48) -> list[tuple[float, float]]:
        """``n`` points (NE, m) on the ellipse's boundary."""
        major, minor, bearing = self.axes_m()
        th = math.radians(bearing)
        out = []
        for i in range(n):
            t = 2.0 * math.pi * i / n
            x, y = major * math.cos(t), minor * math.sin(t)
            out.append((self.impact_ne_m[0] + x * math.cos(th) - y * math.sin(th),
                        self.impact_ne_m[1] + x * math.sin(th) + y * math.cos(th)))
        return out

    def mahalanobis(self, north_m: float, east_m: float) -> float:
        """The point's distance from the mean in standard deviations (inf for a degenerate ellipse
        the point is off)."""
        dn, de = north_m - self.impact_ne_m[0], east_m - self.impact_ne_m[1]
        a, b, c = self.cov_nn_m2, self.cov_ne_m2, self.cov_ee_m2
        det = a * c - b * b
        if det <= 1e-18:
            return 0.0 if math.hypot(dn, de) < 1e-9 else math.inf
        return math.sqrt(max(0.0, (c * dn * dn - 2.0 * b * dn * de + a * de * de) / det))

    def contains(self, north_m: float, east_m: float) -> bool:
        """The point lies inside the :data:`ELLIPSE_PROBABILITY` ellipse."""
        return self.mahalanobis(north_m, east_m) <= ELLIPSE_SCALE


def aim(rocket: RocketState, launcher_vel_ned_mps: Vec3, err: LaunchError) -> RocketState:
    """The rocket leaving with ``err``: its velocity relative to the launcher (``rocket.vel`` minus the
    launcher's own) scaled by the speed factor and turned by the pointing errors."""
    if err == LaunchError():
        return rocket
    v0 = launcher_vel_ned_mps
    rel = (rocket.vel_ned_mps[0] - v0[0], rocket.vel_ned_mps[1] - v0[1], rocket.vel_ned_mps[2] - v0[2])
    speed = math.sqrt(rel[0] ** 2 + rel[1] ** 2 + rel[2] ** 2)
    if speed == 0.0:
        return rocket
    u = (rel[0] / speed, rel[1] / speed, rel[2] / speed)
    right, up = across(u)
    ty, tp = math.tan(err.yaw_rad), math.tan(err.pitch_rad)
    d = tuple(u[i] + ty * right[i] + tp * up[i] for i in range(3))
    k = speed * err.speed_factor / math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    return RocketState(rocket.pos_ned_m, (v0[0] + k * d[0], v0[1] + k * d[1], v0[2] + k * d[2]), rocket.in_flight)


#: Where one flight from a departure state comes down in a given wind: (north, east, time of flight)
#: from the departure, or None if it does not come down.
Lander = Callable[[RocketState, Vec3], "tuple[float, float, float] | None"]


def ballistic_lander(mass_kg: float, drag_area_m2: float, air_density_kgm3: float, gravity_mps2: float) -> Lander:
    """The coast of :mod:`.rocket_ballistic` (the compiled one where it is built), the wind the same at
    every height."""
    def land(rocket: RocketState, wind_ned_mps: Vec3) -> tuple[float, float, float] | None:
        profile: WindProfile = (wind_ned_mps, (0.0, 0.0, 0.0), 1, 1.0, 0.0)
        end, n = coast(rocket, COAST_DT_S, int(COAST_MAX_S / COAST_DT_S), mass_kg, drag_area_m2,
                       air_density_kgm3, gravity_mps2, profile)
        if end.in_flight or not all(math.isfinite(c) for c in end.pos_ned_m):
            return None
        return end.pos_ned_m[0], end.pos_ned_m[1], n * COAST_DT_S
    return land


#: A powered flight's steps (s): during the burn, and after it.  Measured on the J360's 4 km flight:
#: the impact within 3 cm of a 1 ms step's, at a seventieth of the cost.
POWERED_DT_S = (0.02, 0.1)


def powered_lander(body: RocketBody, gravity_mps2: float, t0_s: float) -> Lander:
    """The powered flight of :mod:`.rocket_flight` from ``t0_s`` after ignition (the tube's exit)."""
    def land(rocket: RocketState, wind_ned_mps: Vec3) -> tuple[float, float, float] | None:
        p, v, t = rocket.pos_ned_m, rocket.vel_ned_mps, t0_s
        burn = body.motor.burn_time_s
        while t - t0_s < COAST_MAX_S:
            dt = POWERED_DT_S[0] if t < burn else POWERED_DT_S[1]
            p2, v2 = free_step(p, v, t, dt, body, gravity_mps2, wind_ned_mps)
            if not all(math.isfinite(c) for c in p2):
                return None
            if p2[2] >= 0.0:
                f = p[2] / (p[2] - p2[2]) if p2[2] != p[2] else 1.0
                return p[0] + f * (p2[0] - p[0]), p[1] + f * (p2[1] - p[1]), t + f * dt - t0_s
            p, v, t = p2, v2, t + dt
        return None
    return land


def predict_impact(rocket: RocketState, launcher_vel_ned_mps: Vec3, wind_ned_mps: Vec3,
                   unc: LaunchUncertainty, land: Lander) -> ImpactPrediction | None:
    """The impact of ``rocket`` (its state as it leaves the launcher, NED from home) and its spread.

    ``launcher_vel_ned_mps``: the launcher's own velocity then (the speed and pointing errors act on
    the rocket's velocity relative to it); ``land``: its flight (:func:`ballistic_lander`,
    :func:`powered_lander`).  None when the nominal rocket does not come down.
    """
    nominal = land(rocket, wind_ned_mps)
    if nominal is None:
        return None
    w, s, p = unc.wind_sd_mps, unc.speed_sd_frac, unc.pointing_sd_rad
    wn, we, wd = wind_ned_mps

    def in_wind(k: float, dn: float, de: float) -> tuple[float, float, float] | None:
        return land(rocket, (wn + k * dn, we + k * de, wd))

    def leaving(k: float, ds: float, dp: float, dy: float) -> tuple[float, float, float] | None:
        return land(aim(rocket, launcher_vel_ned_mps, LaunchError(1.0 + k * ds, k * dp, k * dy)), wind_ned_mps)

    # The ±1σ pair of each input with a spread: two winds, then the speed, the pitch and the yaw.
    pairs = [(in_wind(1.0, *d), in_wind(-1.0, *d)) for d in ((w, 0.0), (0.0, w)) if w > 0.0]
    pairs += [(leaving(1.0, *e), leaving(-1.0, *e)) for e in ((s, 0.0, 0.0), (0.0, p, 0.0), (0.0, 0.0, p)) if any(e)]
    n0, e0, tof = nominal
    mean_n, mean_e = n0, e0
    cnn = cne = cee = 0.0
    for plus, minus in pairs:
        if plus is None or minus is None:
            return None
        dn, de = 0.5 * (plus[0] - minus[0]), 0.5 * (plus[1] - minus[1])
        cnn, cne, cee = cnn + dn * dn, cne + dn * de, cee + de * de
        # the second-order term of the mean (Stirling's interpolation)
        mean_n += 0.5 * (plus[0] + minus[0] - 2.0 * n0)
        mean_e += 0.5 * (plus[1] + minus[1] - 2.0 * e0)
    return ImpactPrediction((mean_n, mean_e), cnn, cne, cee, tof)
