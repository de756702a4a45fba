"""Parameters: declared beside their owners, typed, ranged, documented.

Each module that owns parameters declares them as a tuple of :class:`ParamDef`
(ArduPilot's ``@Param``/``@Units``/``@Range`` comments, as data).  A
:class:`ParamStore` gathers one owner's in a fixed order and checks every
write; a :class:`ParamRegistry` shows several owners' stores (the autopilot,
the launcher, the simulator) as the one parameter set a ground station sees,
in an index order frozen at start (MAVSDK's "parameters invariant").

Names follow ArduPilot where the meaning and the units are ArduPilot's
(``ANGLE_MAX`` in centidegrees, ``WPNAV_SPEED`` in cm/s, ``RTL_ALT`` in cm, ...),
so a QGroundControl or MAVProxy user finds what they expect.  Where our
controller differs (model-based rate loop, launch) the names are our own.
Names are at most 16 characters (MAVLink's ``param_id``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Sequence

from sitl.errors import ParamError

MAX_NAME = 16

#: Parameter units → how to reach SI (metres, seconds, radians): divide by a number, or a function.
_TO_SI: dict[str, Callable[[float], float]] = {
    "cm": lambda x: x / 100.0,
    "cm/s": lambda x: x / 100.0,
    "cm/s/s": lambda x: x / 100.0,
    "ms": lambda x: x / 1000.0,
    "cdeg": lambda x: math.radians(x / 100.0),
    "cdeg/s": lambda x: math.radians(x / 100.0),
    "deg": math.radians,
    "deg/s": math.radians,
}


class ParamType(enum.Enum):
    """A parameter's storage type, as ArduPilot's AP_Param types (``AP_Int8`` ... ``AP_Float``).

    ``mav`` is the MAV_PARAM_TYPE a PARAM_VALUE carries, ``ap`` the AP_Param type
    code of ArduPilot's packed parameter file (``@PARAM/param.pck``), ``lo``/``hi``
    the range the type can hold.
    """

    INT8 = ("INT8", 2, 1, -128, 127)
    INT16 = ("INT16", 4, 2, -32768, 32767)
    INT32 = ("INT32", 6, 3, -2**31, 2**31 - 1)
    REAL32 = ("REAL32", 9, 4, -3.4e38, 3.4e38)

    def __init__(self, label: str, mav: int, ap: int, lo: float, hi: float) -> None:
        self.label, self.mav, self.ap, self.lo, self.hi = label, mav, ap, lo, hi

    @property
    def integer(self) -> bool:
        return self is not ParamType.REAL32


INT8, INT16, INT32, REAL32 = ParamType.INT8, ParamType.INT16, ParamType.INT32, ParamType.REAL32


@dataclass(frozen=True, slots=True)
class ParamDef:
    """One parameter: name, default, range (inclusive), units, meaning and storage type."""

    name: str
    default: float
    min: float
    max: float
    units: str
    description: str
    ptype: ParamType = REAL32

    def __post_init__(self) -> None:
        if not (0 < len(self.name) <= MAX_NAME) or not self.name.isascii():
            raise ValueError(f"parameter name {self.name!r} must be 1..{MAX_NAME} ASCII characters")
        if not self.min <= self.default <= self.max:
            raise ValueError(f"{self.name}: default {self.default} outside [{self.min}, {self.max}]")
        if not (self.ptype.lo <= self.min and self.max <= self.ptype.hi):
            raise ValueError(f"{self.name}: range {self.min}..{self.max} does not fit {self.ptype.label}")
        if not self.description:
            raise ValueError(f"{self.name}: needs a description")

    @property
    def integer(self) -> bool:
        """True for the integer types (values are whole numbers)."""
        return self.ptype.integer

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


class _ParamSet:
    """What a store and a registry share: a fixed order of names, and writes of several at once."""

    _names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self._names)

    @property
    def names(self) -> tuple[str, ...]:
        """Names in index order (stable for the set's lifetime)."""
        return self._names

    def set(self, name: str, value: float) -> float:
        raise NotImplementedError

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


class ParamStore(_ParamSet):
    """Current values of one owner's fixed set of parameters, in a fixed order."""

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

    def get_si(self, name: str) -> float:
        """Current value converted to SI from the declared units (cm → m, cm/s → m/s,
        ms → s, cdeg, deg and deg/s → rad and rad/s); other units as they are."""
        d = self.definition(name)
        conv = _TO_SI.get(d.units)
        v = self._values[name]
        return conv(v) if conv is not None else v

    def set(self, name: str, value: float) -> float:
        """Check and store; returns the stored value.  Unknown or out of range: ParamError."""
        x = self.definition(name).check(value)
        if self._values[name] != x:
            self._values[name] = x
            for hook in self._hooks:
                hook(name, x)
        return x

    def on_change(self, hook: Callable[[str, float], None]) -> None:
        """Call ``hook(name, value)`` after each change."""
        self._hooks.append(hook)

    def snapshot(self) -> dict[str, float]:
        """A copy of every value."""
        return dict(self._values)


@dataclass(frozen=True, slots=True)
class ParamAlias:
    """A second name for a parameter, in other units: ``alias = target × factor``.

    For names a newer ArduPilot uses beside the older one we keep (``RTL_ALT_M``
    in metres beside ``RTL_ALT`` in centimetres), so clients that ask for
    either find it.  Both are listed; a write to one changes both.
    """

    name: str
    target: str
    factor: float
    units: str
    description: str


class ParamRegistry(_ParamSet):
    """Several owners' :class:`ParamStore` s as one parameter set, and aliases.

    The index order is the owners' order, then each store's, then the aliases:
    fixed for the registry's lifetime.  A name may belong to one owner only.
    """

    def __init__(self, owners: Sequence[tuple[str, ParamStore]], aliases: Sequence[ParamAlias] = ()) -> None:
        self._owners = tuple(owners)
        self._store_of: dict[str, ParamStore] = {}
        self._owner_of: dict[str, str] = {}
        names: list[str] = []
        for owner, store in self._owners:
            for n in store.names:
                if n in self._store_of:
                    raise ValueError(f"parameter {n} is declared by both {self._owner_of[n]} and {owner}")
                self._store_of[n] = store
                self._owner_of[n] = owner
                names.append(n)
        self._aliases: dict[str, ParamAlias] = {}
        self._alias_defs: dict[str, ParamDef] = {}
        for a in aliases:
            if a.name in self._store_of or a.name in self._aliases or a.target not in self._store_of:
                raise ValueError(f"alias {a.name} of {a.target}: name taken or target unknown")
            t = self._store_of[a.target].definition(a.target)
            lo, hi = sorted((t.min * a.factor, t.max * a.factor))
            self._alias_defs[a.name] = ParamDef(a.name, t.default * a.factor, lo, hi, a.units, a.description)
            self._aliases[a.name] = a
            self._owner_of[a.name] = self._owner_of[a.target]
            names.append(a.name)
        self._names = tuple(names)
        self._index = {n: i for i, n in enumerate(names)}

    def __contains__(self, name: object) -> bool:
        return name in self._store_of or name in self._aliases

    @property
    def alias_names(self) -> tuple[str, ...]:
        """The aliases' names."""
        return tuple(self._aliases)

    def stored_names(self) -> tuple[str, ...]:
        """Every name that holds a value of its own (the aliases left out), in index order."""
        return tuple(n for n in self._names if n not in self._aliases)

    def on_change(self, hook: Callable[[str, float], None]) -> None:
        """Call ``hook(name, value)`` after a change in any owner's store."""
        for _owner, store in self._owners:
            store.on_change(hook)

    def linked(self, name: str) -> tuple[str, ...]:
        """Every name sharing ``name``'s value (itself first): a parameter and its aliases."""
        target = self._aliases[name].target if name in self._aliases else name
        return (name,) + tuple(n for n in (target, *[a.name for a in self._aliases.values() if a.target == target])
                               if n != name)

    @property
    def owners(self) -> tuple[str, ...]:
        """The owners' names, in order."""
        return tuple(o for o, _ in self._owners)

    def store(self, owner: str) -> ParamStore:
        """One owner's store (KeyError if there is no such owner)."""
        for o, s in self._owners:
            if o == owner:
                return s
        raise KeyError(owner)

    def owner(self, name: str) -> str:
        """Who declares ``name`` (ParamError if nobody)."""
        if name not in self:
            raise ParamError(f"unknown parameter {name!r}")
        return self._owner_of[name]

    def _store(self, name: str) -> ParamStore:
        try:
            return self._store_of[name]
        except KeyError:
            raise ParamError(f"unknown parameter {name!r}") from None

    def definition(self, name: str) -> ParamDef:
        if name in self._alias_defs:
            return self._alias_defs[name]
        return self._store(name).definition(name)

    def index(self, name: str) -> int:
        """Position of ``name`` in :attr:`names` (ParamError if unknown)."""
        if name not in self:
            raise ParamError(f"unknown parameter {name!r}")
        return self._index[name]

    def get(self, name: str) -> float:
        a = self._aliases.get(name)
        if a is not None:
            return self._store(a.target).get(a.target) * a.factor
        return self._store(name).get(name)

    def get_si(self, name: str) -> float:
        """As :meth:`ParamStore.get_si` (an alias: its target's SI value)."""
        a = self._aliases.get(name)
        return self._store(name if a is None else a.target).get_si(name if a is None else a.target)

    def set(self, name: str, value: float) -> float:
        """Check and store through the owner's store (its change hooks run); returns the stored value."""
        a = self._aliases.get(name)
        if a is None:
            return self._store(name).set(name, value)
        x = self._alias_defs[name].check(value)
        target = self._store(a.target)
        raw = x / a.factor
        if target.definition(a.target).integer:
            raw = float(round(raw))
        return target.set(a.target, raw) * a.factor

    def snapshot(self) -> dict[str, float]:
        """Every current value, in index order."""
        return {n: self.get(n) for n in self._names}
