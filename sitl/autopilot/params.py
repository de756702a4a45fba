"""Autopilot parameters: declared beside their owners, typed, ranged, documented.

Each module that owns parameters declares them as a tuple of :class:`ParamDef`
(ArduPilot's ``@Param``/``@Units``/``@Range`` comments, as data).  A
:class:`ParamStore` gathers them in a fixed order (the MAVLink index order is
frozen at start, MAVSDK's "parameters invariant") and checks every write.

Names follow ArduPilot where the meaning and the units are ArduPilot's
(``ANGLE_MAX`` in centidegrees, ``WPNAV_SPEED`` in cm/s, ``RTL_ALT`` in cm, ...),
so a QGroundControl or MAVProxy user finds what they expect.  Where our
controller differs (model-based rate loop, launch) the names are our own.
Names are at most 16 characters (MAVLink's ``param_id``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping

from sitl.errors import ParamError

MAX_NAME = 16


@dataclass(frozen=True, slots=True)
class ParamDef:
    """One parameter: name, default, range (inclusive), units and meaning."""

    name: str
    default: float
    min: float
    max: float
    units: str
    description: str
    integer: bool = False

    def __post_init__(self) -> None:
        if not (0 < len(self.name) <= MAX_NAME) or not self.name.isascii():
            raise ValueError(f"parameter name {self.name!r} must be 1..{MAX_NAME} ASCII characters")
        if not self.min <= self.default <= self.max:
            raise ValueError(f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")
        if not self.description:
            raise ValueError(f"{self.name}: needs a description")

    def check(self, value: float) -> float:
        """``value`` converted and range-checked, or :class:`ParamError`."""
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ParamError(f"{self.name}: {value!r} is not a number") from None
        if not math.isfinite(x):
            raise ParamError(f"{self.name}: {value!r} is not finite")
        if self.integer:
            if x != round(x):
                raise ParamError(f"{self.name}: must be a whole number, got {x:g}")
            x = float(round(x))
        if not self.min <= x <= self.max:
            raise ParamError(f"{self.name}: {x:g} is outside {self.min:g}..{self.max:g} {self.units}".rstrip())
        return x


class ParamStore:
    """Current values of a fixed set of parameters, in a fixed order."""

    def __init__(self, definitions: Iterable[ParamDef]) -> None:
        self._defs: dict[str, ParamDef] = {}
        for d in definitions:
            if d.name in self._defs:
                raise ValueError(f"parameter {d.name} declared twice")
            self._defs[d.name] = d
        self._names = tuple(self._defs)
        self._values = {n: d.default for n, d in self._defs.items()}
        self._hooks: list[Callable[[str, float], None]] = []

    def __contains__(self, name: object) -> bool:
        return name in self._defs

    def __len__(self) -> int:
        return len(self._names)

    @property
    def names(self) -> tuple[str, ...]:
        """Names in index order (stable for the store's lifetime)."""
        return self._names

    def definition(self, name: str) -> ParamDef:
        """The declaration of ``name`` (ParamError if unknown)."""
        try:
            return self._defs[name]
        except KeyError:
            raise ParamError(f"unknown parameter {name!r}") from None

    def index(self, name: str) -> int:
        """Position of ``name`` in :attr:`names`."""
        self.definition(name)
        return self._names.index(name)

    def get(self, name: str) -> float:
        """Current value (ParamError if unknown)."""
        self.definition(name)
        return self._values[name]

    def get_int(self, name: str) -> int:
        """Current value of an integer parameter."""
        return int(self.get(name))

    def set(self, name: str, value: float) -> float:
        """Check and store; returns the stored value.  Unknown or out of range: ParamError."""
        x = self.definition(name).check(value)
        if self._values[name] != x:
            self._values[name] = x
            for hook in self._hooks:
                hook(name, x)
        return x

    def apply(self, overrides: Mapping[str, float], source: str = "overrides") -> None:
        """Set several values; all problems are reported together."""
        problems = []
        for name, value in overrides.items():
            try:
                self.set(name, value)
            except ParamError as exc:
                problems.append(str(exc))
        if problems:
            raise ParamError(f"{source}: " + "; ".join(problems))

    def on_change(self, hook: Callable[[str, float], None]) -> None:
        """Call ``hook(name, value)`` after each change."""
        self._hooks.append(hook)

    def snapshot(self) -> dict[str, float]:
        """A copy of every value."""
        return dict(self._values)
