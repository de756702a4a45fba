"""Home-relative geodesy on the WGS-84 ellipsoid.

The simulator integrates in a local NED frame whose origin is home.  Ground
stations want latitude, longitude and altitude, so telemetry converts through
Earth-centred Earth-fixed (ECEF) coordinates exactly: no flat-earth
approximation, so a 10 km flight still lands where a GCS map says it does.

Altitudes are metres above mean sea level as MAVLink reports them; we treat the
WGS-84 ellipsoid height as AMSL (the geoid offset is a constant for a SITL and
ArduPilot SITL does the same).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sitl.core.frames import Vec3

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


@dataclass(frozen=True, slots=True)
class GeoPoint:
    """A geodetic position: degrees and metres above mean sea level."""

    lat_deg: float
    lon_deg: float
    alt_m: float


def geodetic_to_ecef(p: GeoPoint) -> Vec3:
    """Geodetic (WGS-84) → ECEF metres."""
    lat = math.radians(p.lat_deg)
    lon = math.radians(p.lon_deg)
    s, c = math.sin(lat), math.cos(lat)
    n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * s * s)
    return (
        (n + p.alt_m) * c * math.cos(lon),
        (n + p.alt_m) * c * math.sin(lon),
        (n * (1.0 - WGS84_E2) + p.alt_m) * s,
    )


def ecef_to_geodetic(x: float, y: float, z: float) -> GeoPoint:
    """ECEF metres → geodetic (WGS-84), by Bowring's iteration (sub-mm in 3 steps)."""
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - WGS84_E2))
    alt = 0.0
    for _ in range(5):
        s = math.sin(lat)
        n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * s * s)
        alt = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - WGS84_E2 * n / (n + alt)))
    return GeoPoint(math.degrees(lat), math.degrees(lon), alt)


class LocalFrame:
    """The NED tangent frame at a home point, with exact conversions both ways."""

    def __init__(self, home: GeoPoint) -> None:
        self.home = home
        self._origin = geodetic_to_ecef(home)
        lat = math.radians(home.lat_deg)
        lon = math.radians(home.lon_deg)
        sl, cl = math.sin(lat), math.cos(lat)
        so, co = math.sin(lon), math.cos(lon)
        # Rows: north, east, down unit vectors expressed in ECEF.
        self._n = (-sl * co, -sl * so, cl)
        self._e = (-so, co, 0.0)
        self._d = (-cl * co, -cl * so, -sl)

    def ned_to_geodetic(self, ned_m: Vec3) -> GeoPoint:
        """A home-relative NED position (m) → geodetic."""
        n, e, d = ned_m
        ox, oy, oz = self._origin
        x = ox + self._n[0] * n + self._e[0] * e + self._d[0] * d
        y = oy + self._n[1] * n + self._e[1] * e + self._d[1] * d
        z = oz + self._n[2] * n + self._e[2] * e + self._d[2] * d
        return ecef_to_geodetic(x, y, z)

    def geodetic_to_ned(self, p: GeoPoint) -> Vec3:
        """Geodetic → home-relative NED (m)."""
        x, y, z = geodetic_to_ecef(p)
        dx, dy, dz = x - self._origin[0], y - self._origin[1], z - self._origin[2]
        return (
            self._n[0] * dx + self._n[1] * dy + self._n[2] * dz,
            self._e[0] * dx + self._e[1] * dy + self._e[2] * dz,
            self._d[0] * dx + self._d[1] * dy + self._d[2] * dz,
        )
