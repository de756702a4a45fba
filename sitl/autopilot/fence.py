"""The geofence, flown as ArduCopter's AC_Fence, and the rally points RTL may return to.

Fences (``FENCE_TYPE`` bits, as ArduPilot's ``AC_FENCE_TYPE_*``):

* 1 ``ALT_MAX``: higher than ``FENCE_ALT_MAX`` above home;
* 2 ``CIRCLE``: farther than ``FENCE_RADIUS`` from home, horizontally;
* 4 ``POLYGON``: outside every uploaded inclusion polygon or circle, or inside
  an exclusion one (the fence items MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
  5001 / EXCLUSION 5002, NAV_FENCE_CIRCLE_INCLUSION 5003 / EXCLUSION 5004);
* 8 ``ALT_MIN``: lower than ``FENCE_ALT_MIN`` above home, once the vehicle has
  been above it since arming (ArduCopter's floor arms itself the same way).

``FENCE_ENABLE`` (or MAV_CMD_DO_FENCE_ENABLE) switches checking on.  A new
breach while armed and flying takes ``FENCE_ACTION``: 0 report only, 1 RTL
(LAND if RTL is refused), 2 LAND, 3 SmartRTL → RTL → LAND, 4 BRAKE → LAND, 5
SmartRTL → LAND (there is no SmartRTL here, so 3 is RTL and 5 LAND); once in
RTL or LAND nothing more is done.  The breach is cleared when the vehicle is
back inside by ``FENCE_MARGIN``.  Arming is refused outside an enabled fence.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

from sitl.autopilot.mission.items import MissionItem
from sitl.core.frames import Vec3
from sitl.core.geo import GeoPoint, LocalFrame
from sitl.core.params import INT8, ParamDef, ParamStore
from sitl.core.wire import Frame

TYPE_ALT_MAX, TYPE_CIRCLE, TYPE_POLYGON, TYPE_ALT_MIN = 1, 2, 4, 8
#: Fence item commands (MAV_CMD_NAV_FENCE_*).
FENCE_RETURN_POINT, POLY_INCLUSION, POLY_EXCLUSION, CIRCLE_INCLUSION, CIRCLE_EXCLUSION = 5000, 5001, 5002, 5003, 5004
FENCE_COMMANDS = frozenset({FENCE_RETURN_POINT, POLY_INCLUSION, POLY_EXCLUSION, CIRCLE_INCLUSION, CIRCLE_EXCLUSION})

PARAMS = (
    ParamDef("FENCE_ENABLE", 0, 0, 1, "", "Geofence on (1) or off (0)", ptype=INT8),
    ParamDef("FENCE_TYPE", 7, 0, 15, "", "Fences to check: 1 max altitude, 2 circle, 4 polygon, 8 min altitude "
                                         "(a bitmask)", ptype=INT8),
    ParamDef("FENCE_ACTION", 1, 0, 5, "", "On a breach: 0 report, 1 RTL or land, 2 land, 3 SmartRTL or RTL or "
                                          "land, 4 brake or land, 5 SmartRTL or land", ptype=INT8),
    ParamDef("FENCE_ALT_MAX", 100.0, 10.0, 1000.0, "m", "Highest altitude above home"),
    ParamDef("FENCE_ALT_MIN", -10.0, -100.0, 100.0, "m", "Lowest altitude above home (once reached)"),
    ParamDef("FENCE_RADIUS", 300.0, 30.0, 10000.0, "m", "Largest horizontal distance from home"),
    ParamDef("FENCE_MARGIN", 2.0, 1.0, 10.0, "m", "A breach clears this far back inside the fence"),
    ParamDef("RALLY_LIMIT_KM", 0.3, 0.0, 50.0, "km", "RTL ignores rally points farther than this (0: no limit)"),
    ParamDef("RALLY_INCL_HOME", 1, 0, 1, "", "RTL may choose home when it is closer than every rally point",
             ptype=INT8),
)


class Breach(enum.IntFlag):
    """Which fences are breached (the FENCE_TYPE bits)."""

    NONE = 0
    ALT_MAX = TYPE_ALT_MAX
    CIRCLE = TYPE_CIRCLE
    POLYGON = TYPE_POLYGON
    ALT_MIN = TYPE_ALT_MIN


@dataclass(frozen=True, slots=True)
class Zone:
    """An uploaded polygon (NE vertices, m) or circle (centre NE, radius), inclusion or exclusion."""

    inclusion: bool
    vertices_ne_m: tuple[tuple[float, float], ...] = ()
    centre_ne_m: tuple[float, float] | None = None
    radius_m: float = 0.0

    def signed_distance_m(self, n: float, e: float) -> float:
        """Distance to the boundary, positive inside."""
        if self.centre_ne_m is not None:
            return self.radius_m - math.hypot(n - self.centre_ne_m[0], e - self.centre_ne_m[1])
        d = min(_segment_distance(n, e, a, b) for a, b in zip(self.vertices_ne_m,
                                                             self.vertices_ne_m[1:] + self.vertices_ne_m[:1]))
        return d if _inside_polygon(n, e, self.vertices_ne_m) else -d


def _segment_distance(n: float, e: float, a: tuple[float, float], b: tuple[float, float]) -> float:
    dn, de = b[0] - a[0], b[1] - a[1]
    length2 = dn * dn + de * de
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((n - a[0]) * dn + (e - a[1]) * de) / length2))
    return math.hypot(n - (a[0] + t * dn), e - (a[1] + t * de))


def _inside_polygon(n: float, e: float, vertices: tuple[tuple[float, float], ...]) -> bool:
    """Ray casting (even-odd rule)."""
    inside = False
    j = len(vertices) - 1
    for i in range(len(vertices)):
        (ni, ei), (nj, ej) = vertices[i], vertices[j]
        if (ei > e) != (ej > e) and n < (nj - ni) * (e - ei) / (ej - ei) + ni:
            inside = not inside
        j = i
    return inside


def _ne(item: MissionItem, local: LocalFrame) -> tuple[float, float]:
    if item.frame == Frame.LOCAL_NED:
        return item.x, item.y
    n, e, _ = local.geodetic_to_ned(GeoPoint(item.x, item.y, local.home.alt_m))
    return n, e


def zones_from_items(items: list[MissionItem], local: LocalFrame) -> tuple[list[Zone], list[str]]:
    """The fence items as zones, and a problem for each item that could not be used."""
    zones: list[Zone] = []
    problems: list[str] = []
    i = 0
    while i < len(items):
        it = items[i]
        if it.command in (CIRCLE_INCLUSION, CIRCLE_EXCLUSION):
            if it.param1 > 0:
                zones.append(Zone(it.command == CIRCLE_INCLUSION, centre_ne_m=_ne(it, local), radius_m=it.param1))
            else:
                problems.append(f"fence item {it.seq}: circle radius {it.param1:g} m")
            i += 1
        elif it.command in (POLY_INCLUSION, POLY_EXCLUSION):
            count = int(it.param1) if it.param1 == it.param1 else 0
            group = items[i:i + count]
            if count < 3 or len(group) < count or any(g.command != it.command for g in group):
                problems.append(f"fence item {it.seq}: polygon of {count} vertices is incomplete")
                i += 1
                continue
            zones.append(Zone(it.command == POLY_INCLUSION, vertices_ne_m=tuple(_ne(g, local) for g in group)))
            i += count
        else:
            i += 1  # the return point, or an item that is not a fence (refused at upload)
    return zones, problems


@dataclass
class FenceState:
    """What the fence saw last (FENCE_STATUS)."""

    breaches: Breach = Breach.NONE
    breach_count: int = 0
    last_breach_ms: int = 0
    floor_armed: bool = False
    action_taken: bool = False
    zones: list[Zone] = field(default_factory=list)


class Fence:
    """The geofence of one vehicle (see the module docstring)."""

    def __init__(self, params: ParamStore) -> None:
        self.params = params
        self.state = FenceState()

    def load(self, items: list[MissionItem], local: LocalFrame) -> list[str]:
        """New fence items (a completed upload); returns the problems found in them."""
        zones, problems = zones_from_items(items, local)
        self.state.zones = zones
        return problems

    def reset(self) -> None:
        zones = self.state.zones
        self.state = FenceState(zones=zones)

    @property
    def enabled(self) -> bool:
        return self.params.get_int("FENCE_ENABLE") == 1

    def present(self) -> int:
        """The FENCE_TYPE bits that can be checked (POLYGON only with an uploaded zone)."""
        t = self.params.get_int("FENCE_TYPE")
        if not self.state.zones:
            t &= ~TYPE_POLYGON
        return t

    def _horizontal(self, north_m: float, east_m: float, home_ned_m: Vec3, t: int) -> list[tuple[float, Breach, str]]:
        """The horizontal fences of FENCE_TYPE bits ``t`` at a point: (signed distance m, positive inside;
        which fence; what limits it, "the fence" or "an exclusion zone"), the inclusion zones as one."""
        out: list[tuple[float, Breach, str]] = []
        if t & TYPE_CIRCLE:
            out.append((self.params.get("FENCE_RADIUS") - math.hypot(north_m - home_ned_m[0], east_m - home_ned_m[1]),
                        Breach.CIRCLE, "the fence"))
        if t & TYPE_POLYGON:
            inc = [z.signed_distance_m(north_m, east_m) for z in self.state.zones if z.inclusion]
            if inc:
                out.append((max(inc), Breach.POLYGON, "the fence"))
            out += [(-z.signed_distance_m(north_m, east_m), Breach.POLYGON, "an exclusion zone")
                    for z in self.state.zones if not z.inclusion]
        return out

    def _margins(self, pos_ned_m: Vec3, home_ned_m: Vec3) -> dict[Breach, float]:
        """Signed distance (m, positive inside) to each present fence."""
        p = self.params
        t = self.present()
        alt = home_ned_m[2] - pos_ned_m[2]
        out: dict[Breach, float] = {}
        if t & TYPE_ALT_MAX:
            out[Breach.ALT_MAX] = p.get("FENCE_ALT_MAX") - alt
        for margin, kind, _ in self._horizontal(pos_ned_m[0], pos_ned_m[1], home_ned_m, t):
            out[kind] = min(out[kind], margin) if kind in out else margin
        if t & TYPE_ALT_MIN and self.state.floor_armed:
            out[Breach.ALT_MIN] = alt - p.get("FENCE_ALT_MIN")
        return out

    def horizontal_margin_m(self, north_m: float, east_m: float, home_ned_m: Vec3) -> tuple[float, str] | None:
        """A ground point's least signed distance (m, positive inside) to the horizontal fences FENCE_TYPE
        declares (the circle, the uploaded zones; FENCE_ENABLE aside), and what limits it: "the fence"
        or "an exclusion zone".  None: no horizontal fence is declared."""
        fences = self._horizontal(north_m, east_m, home_ned_m, self.present())
        if not fences:
            return None
        margin, _, what = min(fences, key=lambda f: f[0])
        return margin, what

    def outside(self, pos_ned_m: Vec3, home_ned_m: Vec3) -> Breach:
        """The fences the position is outside of (ignoring FENCE_ENABLE)."""
        out = Breach.NONE
        for kind, margin in self._margins(pos_ned_m, home_ned_m).items():
            if margin < 0:
                out |= kind
        return out

    def check(self, pos_ned_m: Vec3, home_ned_m: Vec3, armed: bool, now_ms: int) -> Breach:
        """One check; returns the breaches that are new this time (the caller acts on them)."""
        st = self.state
        if not armed:
            st.floor_armed = False
        elif not st.floor_armed and home_ned_m[2] - pos_ned_m[2] > self.params.get("FENCE_ALT_MIN"):
            st.floor_armed = True
        if not self.enabled:
            st.breaches, st.action_taken = Breach.NONE, False
            return Breach.NONE
        margins = self._margins(pos_ned_m, home_ned_m)
        clear = self.params.get("FENCE_MARGIN")
        now = Breach.NONE
        for kind, m in margins.items():
            if m < 0 or (kind in st.breaches and m < clear):
                now |= kind  # outside, or not yet back inside by the margin
        new = now & ~st.breaches
        if new:
            st.breach_count += 1
            st.last_breach_ms = now_ms
        if not now:
            st.action_taken = False
        st.breaches = now
        return new
