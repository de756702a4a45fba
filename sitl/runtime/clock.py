"""Time.  The one module of the package that reads the wall clock.

The simulation has one timeline: integer microseconds since start (``t_us``),
advanced only by physics steps.  A *clock* decides how that timeline relates to
the wall clock:

* :class:`RealTimeClock` paces simulated time to the wall, optionally sped up
  (``speedup=10`` runs ten simulated seconds per wall second), with the
  sleep-debt scheme of ArduPilot's ``Aircraft::sync_frame_time``: if the
  simulation falls behind by more than 0.1 s it stops trying to catch up;
* :class:`AsFastAsPossibleClock` never waits;
* :class:`ManualClock` is for tests: time moves only when the test moves it.

Each clock also gives the *link timeline* that protocol timeouts run on.  A
peer's latency is wall time, so a retry timer that ran on simulated time would
fire 100 times too early at 100x: at a fixed speed-up the link timeline is
simulated time divided by the speed-up (ArduPilot scales its SITL timeouts the
same way), as fast as possible it is the wall clock, and in real time and
manual stepping it is simulated time itself.
"""

from __future__ import annotations

import time
from typing import Protocol


def wall_monotonic_s() -> float:
    """Seconds on a monotonic wall clock (for pacing and measurement)."""
    return time.monotonic()


def unix_time_s() -> float:
    """Seconds since the Unix epoch (for time stamps that must be absolute)."""
    return time.time()


class Clock(Protocol):
    """How simulated time relates to the wall."""

    def delay_s(self, sim_t_us: int) -> float:
        """Wall seconds to wait before simulated time ``sim_t_us`` is due (0 if due)."""

    def link_us(self, sim_t_us: int) -> int:
        """The link timeline (µs) at simulated time ``sim_t_us``."""

    @property
    def speedup(self) -> float | None:
        """Simulated seconds per wall second, or None when unbounded."""


class RealTimeClock:
    """Simulated time paced to the wall clock, ``speedup`` times faster."""

    #: Behind by more than this (s), the clock re-anchors; more than the run loop's longest sleep.
    MAX_LAG_S = 1.5

    def __init__(self, speedup: float = 1.0) -> None:
        if not speedup > 0.0:
            raise ValueError(f"speed-up must be positive, got {speedup!r}")
        self._speedup = float(speedup)
        self._wall0: float | None = None
        self._sim0_us = 0

    @property
    def speedup(self) -> float | None:
        return self._speedup

    def delay_s(self, sim_t_us: int) -> float:
        now = wall_monotonic_s()
        if self._wall0 is None:
            self._wall0, self._sim0_us = now, sim_t_us
        due = self._wall0 + (sim_t_us - self._sim0_us) * 1e-6 / self._speedup
        lag = now - due
        if lag > self.MAX_LAG_S:
            # Too far behind (a slow machine, a debugger): re-anchor rather than
            # run a burst of catch-up steps.
            self._wall0, self._sim0_us = now - self.MAX_LAG_S, sim_t_us
            return 0.0
        return max(0.0, -lag)

    def link_us(self, sim_t_us: int) -> int:
        return int(sim_t_us / self._speedup)


class AsFastAsPossibleClock:
    """No pacing; protocol timeouts on the wall clock."""

    def __init__(self) -> None:
        self._wall0 = wall_monotonic_s()

    @property
    def speedup(self) -> float | None:
        return None

    def delay_s(self, sim_t_us: int) -> float:
        return 0.0

    def link_us(self, sim_t_us: int) -> int:
        return int((wall_monotonic_s() - self._wall0) * 1e6)


class ManualClock:
    """A clock for tests: the test advances time; nothing waits."""

    def __init__(self, start_us: int = 0) -> None:
        self.now_us = start_us

    @property
    def speedup(self) -> float | None:
        return None

    def advance(self, dt_us: int) -> int:
        """Move time forward by ``dt_us`` µs and return the new time."""
        if dt_us < 0:
            raise ValueError("time does not run backwards")
        self.now_us += dt_us
        return self.now_us

    def delay_s(self, sim_t_us: int) -> float:
        return 0.0

    def link_us(self, sim_t_us: int) -> int:
        return sim_t_us


def make_clock(speedup: float | str | None) -> Clock:
    """``1`` → real time, a number → sped up, ``"max"`` or None → as fast as possible."""
    if speedup is None or speedup == "max":
        return AsFastAsPossibleClock()
    return RealTimeClock(float(speedup))
