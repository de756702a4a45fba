"""Fixed-step classical Runge–Kutta (RK4).

The rigid body is driven by inputs that change within a step (the rotor speeds
follow their first-order lag, solved exactly in :mod:`sitl.physics.rotors`).
RK4 samples its input at the start, the middle and the end of the step, so the
integrator takes the input at those three times instead of a function of t:
the scheme stays fourth order for the non-autonomous system.

The quaternion is renormalised after each step (RK4 does not preserve its norm
exactly; the drift is O(dt⁵) per step, renormalising keeps it from adding up).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence, TypeVar

U = TypeVar("U")
State = Sequence[float]


def rk4_step(f: Callable[[State, U, Any], State], x: State, dt_s: float,
             u_start: U, u_mid: U, u_end: U, ctx: Any = None) -> list[float]:
    """Advance ``x`` by one RK4 step of ``dt_s`` seconds.

    ``f(x, u, ctx)`` returns dx/dt; ``u_start``, ``u_mid`` and ``u_end`` are the
    input at t, t + dt/2 and t + dt; ``ctx`` is passed through unchanged (the
    model's constants).
    """
    h = 0.5 * dt_s
    k1 = f(x, u_start, ctx)
    k2 = f([a + h * b for a, b in zip(x, k1)], u_mid, ctx)
    k3 = f([a + h * b for a, b in zip(x, k2)], u_mid, ctx)
    k4 = f([a + dt_s * b for a, b in zip(x, k3)], u_end, ctx)
    s = dt_s / 6.0
    return [a + s * (b + 2.0 * c + 2.0 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]


def renormalize_quaternion(x: list[float], start: int = 6) -> None:
    """Scale the quaternion at ``x[start:start+4]`` to unit norm, in place."""
    w, qx, qy, qz = x[start:start + 4]
    n = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
    if n == 0.0 or not math.isfinite(n):
        return  # the caller's finiteness check reports it
    inv = 1.0 / n
    x[start:start + 4] = (w * inv, qx * inv, qy * inv, qz * inv)
