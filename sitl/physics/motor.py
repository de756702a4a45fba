"""Rocket motors: a thrust curve, and the propellant it burns.

The curve is read from a RASP ``.eng`` file, the format rocketry tools share
(ThrustCurve.org, OpenRocket, RocketPy): ``;`` comments, a header line
``DESIGNATION DIAMETER_MM LENGTH_MM DELAYS PROPELLANT_KG TOTAL_KG MAKER``, then
``TIME_S THRUST_N`` pairs, the curve starting from (0, 0) and ending at zero
thrust.  Or it is *synthetic*, from a total impulse, a burn time and a shape,
for a motor without a published curve (say so where it is used).

Thrust is linear between the points; the propellant burns in proportion to the
impulse delivered (the assumption of RASP and of RocketPy's solid motors), so
the motor's mass is ``total − propellant × I(t) / I_total``.  Pure: no files
are read here except by :func:`load_eng`.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from pathlib import Path


class MotorError(ValueError):
    """A motor file or definition is wrong; the message names the file and line."""


@dataclass(frozen=True)
class Motor:
    """A thrust curve and its masses.  ``times_s`` start at 0 and rise; thrust in N."""

    designation: str
    times_s: tuple[float, ...]
    thrust_n: tuple[float, ...]
    propellant_kg: float
    total_kg: float
    diameter_m: float = 0.0
    length_m: float = 0.0
    maker: str = ""
    source: str = ""

    def __post_init__(self) -> None:
        # Cumulative impulse at each point (trapezoids), for the mass and I(t).
        cum = [0.0]
        for i in range(1, len(self.times_s)):
            dt = self.times_s[i] - self.times_s[i - 1]
            cum.append(cum[-1] + 0.5 * (self.thrust_n[i] + self.thrust_n[i - 1]) * dt)
        object.__setattr__(self, "_cum", tuple(cum))

    @property
    def burn_time_s(self) -> float:
        return self.times_s[-1]

    @property
    def total_impulse_ns(self) -> float:
        return self._cum[-1]  # type: ignore[attr-defined]  # _cum is set in __post_init__ of a frozen dataclass

    @property
    def dry_kg(self) -> float:
        """The motor's mass when burnt out (case, nozzle)."""
        return self.total_kg - self.propellant_kg

    def thrust(self, t_s: float) -> float:
        """Thrust (N) ``t_s`` after ignition: linear between the curve's points, 0 outside."""
        ts = self.times_s
        if t_s <= 0.0 or t_s >= ts[-1]:
            return 0.0
        i = bisect.bisect_right(ts, t_s)
        t0, t1 = ts[i - 1], ts[i]
        f0, f1 = self.thrust_n[i - 1], self.thrust_n[i]
        return f0 + (f1 - f0) * (t_s - t0) / (t1 - t0)

    def impulse(self, t_s: float) -> float:
        """Impulse delivered by ``t_s`` (N·s)."""
        ts = self.times_s
        if t_s <= 0.0:
            return 0.0
        if t_s >= ts[-1]:
            return self.total_impulse_ns
        i = bisect.bisect_right(ts, t_s)
        f = self.thrust(t_s)
        return self._cum[i - 1] + 0.5 * (self.thrust_n[i - 1] + f) * (t_s - ts[i - 1])  # type: ignore[attr-defined]  # _cum is set in __post_init__ of a frozen dataclass

    def mass(self, t_s: float) -> float:
        """The motor's mass (kg) ``t_s`` after ignition: propellant burnt in proportion to impulse."""
        if self.total_impulse_ns <= 0.0:
            return self.total_kg
        return self.total_kg - self.propellant_kg * self.impulse(t_s) / self.total_impulse_ns

    def cut_at(self, t_s: float) -> "Motor":
        """This motor burning short: thrust stops at ``t_s`` and the propellant left stays in it (a
        burn-through, a nozzle lost); ``t_s`` at or after the burn's end: the motor itself."""
        if t_s >= self.burn_time_s:
            return self
        t_s = max(t_s, 1e-6)
        i = bisect.bisect_right(self.times_s, t_s)
        burnt = self.propellant_kg * self.impulse(t_s) / self.total_impulse_ns if self.total_impulse_ns > 0 else 0.0
        # the thrust at the cut, then none a microsecond later (an abrupt end, not a ramp)
        return Motor(f"{self.designation} (cut at {t_s:.2f} s)", self.times_s[:i] + (t_s, t_s + 1e-6),
                     self.thrust_n[:i] + (self.thrust(t_s), 0.0), burnt, self.total_kg, self.diameter_m,
                     self.length_m, self.maker, self.source)

    def after(self, t_s: float) -> "Motor":
        """What is left of this motor ``t_s`` after ignition, as a motor lit now: the rest of its curve
        and its mass then (a rocket held in the tube while the motor burns, then let go)."""
        if t_s <= 0.0:
            return self
        left = self.total_kg - self.mass(t_s)   # the propellant already burnt
        if t_s >= self.burn_time_s:
            return Motor(f"{self.designation} (burnt out)", (0.0, 1e-6), (0.0, 0.0), 0.0, self.total_kg - left,
                         self.diameter_m, self.length_m, self.maker, self.source)
        i = bisect.bisect_right(self.times_s, t_s)
        times = (0.0,) + tuple(t - t_s for t in self.times_s[i:])
        thrust = (self.thrust(t_s),) + self.thrust_n[i:]
        return Motor(f"{self.designation} (after {t_s:.2f} s)", times, thrust, self.propellant_kg - left,
                     self.total_kg - left, self.diameter_m, self.length_m, self.maker, self.source)


def parse_eng(text: str, source: str) -> Motor:
    """A motor from the text of a RASP ``.eng`` file (the first motor in it)."""
    header = None
    points: list[tuple[float, float]] = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        where = f"{source}:{n}"
        if header is None:
            if len(parts) < 7:
                raise MotorError(f"{where}: expected the header 'DESIGNATION DIAMETER_MM LENGTH_MM DELAYS "
                                 f"PROPELLANT_KG TOTAL_KG MAKER', got {raw.strip()!r}")
            try:
                dia, length, prop, total = float(parts[1]), float(parts[2]), float(parts[4]), float(parts[5])
            except ValueError:
                raise MotorError(f"{where}: header fields 2, 3, 5 and 6 must be numbers, got {raw.strip()!r}") from None
            if not (0 < prop < total and all(math.isfinite(v) and v > 0 for v in (dia, length, total))):
                raise MotorError(f"{where}: needs 0 < propellant mass < total mass and a positive size")
            header = (parts[0], dia, length, prop, total, " ".join(parts[6:]))
            continue
        if len(parts) != 2:
            raise MotorError(f"{where}: expected 'TIME_S THRUST_N', got {raw.strip()!r}")
        try:
            t, f = float(parts[0]), float(parts[1])
        except ValueError:
            raise MotorError(f"{where}: expected two numbers, got {raw.strip()!r}") from None
        if not (math.isfinite(t) and math.isfinite(f) and t >= 0 and f >= 0):
            raise MotorError(f"{where}: time and thrust must be finite and not negative")
        if points and t <= points[-1][0]:
            raise MotorError(f"{where}: time {t:g} s does not follow {points[-1][0]:g} s")
        points.append((t, f))
    if header is None or len(points) < 2:
        raise MotorError(f"{source}: no motor in the file (a header line and at least two points)")
    if points[0][0] > 0.0:
        points.insert(0, (0.0, 0.0))
    if points[-1][1] != 0.0:
        raise MotorError(f"{source}: the curve must end at zero thrust (burnout)")
    name, dia, length, prop, total, maker = header
    return Motor(name, tuple(p[0] for p in points), tuple(p[1] for p in points), prop, total,
                 dia / 1000.0, length / 1000.0, maker, source)


def load_eng(path: str | Path) -> Motor:
    """Read a ``.eng`` file (MotorError naming it for anything wrong)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise MotorError(f"{p}: cannot read: {exc}") from None
    return parse_eng(text, str(p))


SHAPES = ("flat", "progressive", "regressive")


def synthetic(designation: str, total_impulse_ns: float, burn_time_s: float, propellant_kg: float,
              total_kg: float, shape: str = "flat") -> Motor:
    """A motor with no published curve: ``total_impulse_ns`` over ``burn_time_s``, shaped
    ``flat`` (constant after a 5 % rise), ``progressive`` (rising) or ``regressive`` (falling)."""
    if shape not in SHAPES:
        raise MotorError(f"motor shape must be one of {SHAPES}, got {shape!r}")
    if not (total_impulse_ns > 0 and burn_time_s > 0 and 0 < propellant_kg < total_kg):
        raise MotorError("a synthetic motor needs a positive impulse and burn time, 0 < propellant < total mass")
    b = burn_time_s
    shapes: dict[str, list[tuple[float, float]]] = {
           "flat": [(0, 0), (0.05, 1), (0.95, 1), (1, 0)],
           "progressive": [(0, 0), (0.05, 0.6), (0.95, 1.4), (1, 0)],
           "regressive": [(0, 0), (0.05, 1.4), (0.95, 0.6), (1, 0)]}
    rel = shapes[shape]
    # Scale so the curve's trapezoidal impulse is exactly the total impulse.
    unit = sum(0.5 * (rel[i][1] + rel[i - 1][1]) * (rel[i][0] - rel[i - 1][0]) for i in range(1, len(rel))) * b
    k = total_impulse_ns / unit
    return Motor(designation, tuple(x * b for x, _ in rel), tuple(y * k for _, y in rel), propellant_kg, total_kg,
                 source="synthetic")
