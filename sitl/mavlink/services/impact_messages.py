"""The predicted impact, live: where the rocket would land if fired now, for a ground station's map.

While the vehicle carries a rocket and is off the ground, once a second of simulated time:

* an **ADSB_VEHICLE** at the predicted impact point, callsign ``IMPACT``, on the
  ground (altitude AMSL of the ground plane), its heading the bearing of the
  ellipse's major axis, in ArduPilot's own form for a point that is not an
  aircraft: its object-avoidance database sends each obstacle as an ADSB_VEHICLE
  with emitter type 255 and the obstacle's radius in ``squawk`` (cm)
  (``AP_OADatabase::send_adsb_vehicle``); here the radius is the ellipse's
  semi-major axis.  Why this message: QGroundControl draws every ADSB_VEHICLE it
  hears on its fly view's map (its ADSB vehicle manager), and MAVProxy's ``adsb``
  module draws it on its map with a circle of that radius; neither needs a dialect
  or a plugin.  A mission or rally item would be written into the vehicle's stores,
  and a second MAVLink system would be taken for a vehicle.  Its ICAO address is
  ``0x00EE00 + sysid``, one per vehicle, in the band MAVProxy takes as a real
  address (it would re-type the lowest and highest ones as its own test obstacles).
* the figures as **NAMED_VALUE_FLOAT** (NE from home, m; see
  :mod:`sitl.physics.impact_prediction` for the 95 % ellipse)::

      IMP_N, IMP_E   the predicted impact point
      IMP_RNG        its horizontal distance from the vehicle (m)
      IMP_SMAJ, IMP_SMIN, IMP_BRG   the ellipse's semi-axes (m), the major axis's bearing (deg)
      IMP_TOF        the rocket's time of flight (s)

The prediction is the one range safety checks a launch against
(:mod:`sitl.runtime.range_safety`), made from the autopilot's estimate.
"""

from __future__ import annotations

import math

from sitl.mavlink.dialect import MAV
from sitl.mavlink.encoders.system import named_float
from sitl.mavlink.services.service import Context, Out, Service

PERIOD_US = 1_000_000
ICAO_BASE = 0x00EE00
CALLSIGN = b"IMPACT"
#: ArduPilot's emitter type for an object-avoidance database item (not in MAVLink's ADSB_EMITTER_TYPE)
EMITTER_OBSTACLE = 255


class ImpactService(Service):
    """Sends the predicted impact at 1 Hz (see the module docstring)."""

    def __init__(self) -> None:
        self._next_us = 0

    def next_due_us(self) -> int:
        """When (simulated µs) the next prediction is due."""
        return self._next_us

    def tick(self, ctx: Context) -> list[Out]:
        if ctx.sim_us < self._next_us:
            return []
        self._next_us = ctx.sim_us + PERIOD_US
        if ctx.vehicle.landed:
            return []
        pred = ctx.launcher.predict_impact()
        if pred is None:
            return []
        n, e = pred.impact_ne_m
        major, minor, bearing = pred.axes_m()
        veh = ctx.vehicle
        geo = veh.local.ned_to_geodetic((n, e, 0.0))   # on the ground plane, where the coasts end
        pos = veh.state.pos_ned_m
        flags = (MAV.ADSB_FLAGS_VALID_COORDS | MAV.ADSB_FLAGS_VALID_ALTITUDE | MAV.ADSB_FLAGS_VALID_HEADING
                 | MAV.ADSB_FLAGS_VALID_CALLSIGN)
        adsb = MAV.MAVLink_adsb_vehicle_message(
            ICAO_BASE + ctx.sysid, int(round(geo.lat_deg * 1e7)), int(round(geo.lon_deg * 1e7)),
            MAV.ADSB_ALTITUDE_TYPE_GEOMETRIC, int(round(geo.alt_m * 1000)), int(round(bearing * 100)) % 36000,
            0, 0, CALLSIGN, EMITTER_OBSTACLE, 0, flags, min(65535, int(round(major * 100.0))))
        values = (("IMP_N", n), ("IMP_E", e), ("IMP_RNG", math.hypot(n - pos[0], e - pos[1])),
                  ("IMP_SMAJ", major), ("IMP_SMIN", minor), ("IMP_BRG", bearing), ("IMP_TOF", pred.time_of_flight_s))
        return [Out(adsb)] + [Out(named_float(ctx, k, v)) for k, v in values]
