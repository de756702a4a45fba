"""Bisection (the study's "dichotomy"), with every iteration recorded.

``f`` may come from anywhere: a closed form, a :class:`~sitl.Simulation`, or a
simulator over MAVLink.  It returns a real number, or None (or a complex
number) where it is undefined, e.g. below the study's minimum launch velocity
or when the simulator refuses the launch.

Two rules:

* ``"thesis"``: the study's procedure.  It keeps ``[a, b]`` and moves ``b`` only
  when ``f(a)·f(c) < 0``, a test that is false when ``f(a)`` is undefined.  On
  [50, 60] neither of the study's functions changes sign, so every step moves
  ``a`` and the iteration walks to the upper bound in 24 steps (Tables 4, 8).
* ``"standard"``: refuses a bracket without a sign change (and says what f is at
  both ends); otherwise it converges to the root.

Each :class:`Iteration` carries the quantities of the study's Figs. 3-6: the
midpoint, f there, the bracket and its width, the convergence ratio
``|c_n − c_{n−1}| / |c_{n−1} − c_{n−2}|`` (½ for bisection) and the error
estimate, half the bracket width (the bound on the distance to a root).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

Value = Optional[float]
RULES = ("thesis", "standard")


@dataclass(frozen=True, slots=True)
class Iteration:
    """One bisection step, with the bracket *after* the step."""

    iteration: int
    midpoint: float
    value: Value
    lower: float
    upper: float
    width: float
    convergence_ratio: Value
    error_estimate: float


@dataclass
class BisectionResult:
    """What a bisection did and what it found."""

    rule: str
    lower: float
    upper: float
    tolerance: float
    iterations: list[Iteration] = field(default_factory=list)
    root: Value = None
    converged: bool = False
    message: str = ""
    f_lower: Value = None
    f_upper: Value = None


def as_real(v: object) -> Value:
    """A function value as a float, or None when undefined (None, complex, NaN)."""
    if v is None:
        return None
    if isinstance(v, complex):
        if v.imag != 0.0:
            return None
        v = v.real
    x = float(v)  # type: ignore[arg-type]  # None and NaN are handled above: v is a number here
    return x if math.isfinite(x) else None


def _fmt(v: Value) -> str:
    return "undefined" if v is None else f"{v:.6g}"


def _sign_change(fa: Value, fb: Value) -> bool:
    return fa is not None and fb is not None and fa * fb < 0.0


def bisect(f: Callable[[float], object], lower: float, upper: float, tol: float = 1e-6,
           rule: str = "standard", max_iterations: int = 200,
           progress: Callable[[Iteration], None] | None = None) -> BisectionResult:
    """Bisect ``f`` on ``[lower, upper]`` until the bracket is narrower than ``tol``."""
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
        raise ValueError(f"need finite lower < upper, got [{lower}, {upper}]")
    if not tol > 0.0:
        raise ValueError(f"tolerance must be positive, got {tol}")
    res = BisectionResult(rule, lower, upper, tol)
    a, b = lower, upper
    fa = as_real(f(a))
    res.f_lower = fa
    if rule == "standard":
        fb = as_real(f(b))
        res.f_upper = fb
        if fa == 0.0 or fb == 0.0:
            res.root, res.converged = (a if fa == 0.0 else b), True
            res.message = f"root {res.root:.6g} at the bracket's end"
            return res
        if not _sign_change(fa, fb):
            res.message = (f"no sign change on [{lower:g}, {upper:g}]: f({lower:g}) = {_fmt(fa)}, "
                           f"f({upper:g}) = {_fmt(fb)}; bisection needs f(a)·f(b) < 0")
            return res
    mids: list[float] = []
    moved_lower = moved_upper = False
    for n in range(1, max_iterations + 1):
        c = 0.5 * (a + b)
        fc = as_real(f(c))
        if rule == "standard" and fc == 0.0:
            a = b = c
        elif _sign_change(fa, fc):
            b, moved_upper = c, True
        else:
            # The study's branch: also taken when f(a) or f(c) is undefined.
            a, fa, moved_lower = c, fc, True
        mids.append(c)
        ratio = None
        if len(mids) >= 3 and mids[-2] != mids[-3]:
            ratio = abs(mids[-1] - mids[-2]) / abs(mids[-2] - mids[-3])
        it = Iteration(n, c, fc, a, b, b - a, ratio, 0.5 * (b - a))
        res.iterations.append(it)
        if progress is not None:
            progress(it)
        if b - a < tol:
            break
    last = res.iterations[-1]
    if rule == "thesis" and not moved_upper:
        res.message = (f"no sign change on [{lower:g}, {upper:g}]: the iteration walked to the upper "
                       f"bound ({last.midpoint:.6f}); it is the bracket's end, not a root")
        return res
    if rule == "thesis" and not moved_lower:
        res.message = (f"no sign change on [{lower:g}, {upper:g}]: the iteration walked to the lower "
                       f"bound ({last.midpoint:.6f}); it is the bracket's end, not a root")
        return res
    if last.width < tol:
        res.root, res.converged = 0.5 * (last.lower + last.upper), True
        res.message = f"root {res.root:.6g} (bracket width {last.width:.3g} < {tol:g})"
    else:
        res.message = f"stopped after {max_iterations} iterations, bracket width {last.width:.3g}"
    return res
