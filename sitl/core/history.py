"""A short past, kept as rows of floats: the GPS delay line and the estimator's past states.

Both are written at every 400 Hz tick and read a few times a second (the state
at the moment a GPS solution describes).  The rows live flat in one
``array('d')`` (the time in µs first, then the values), so that a batch of
ticks run in C (:mod:`sitl.runtime.quiet`) hands its rows over as one
``bytes`` instead of a Python object a row.
"""

from __future__ import annotations

from array import array
from typing import Iterator

#: Rows dropped from the front are reclaimed once this many have gathered.
COMPACT_ROWS = 2048


class History:
    """Rows ``(t_us, v1, .., v_width)`` oldest first, each kept while newer than ``span_us`` before
    the latest row's time."""

    __slots__ = ("width", "span_us", "data", "_first")

    def __init__(self, width: int, span_us: float) -> None:
        self.width = width
        self.span_us = span_us
        self.data = array("d")
        self._first = 0  # index of the oldest kept row

    def clear(self) -> None:
        del self.data[:]
        self._first = 0

    def __len__(self) -> int:
        return len(self.data) // (self.width + 1) - self._first

    def __iter__(self) -> Iterator[tuple[float, ...]]:
        w, d = self.width + 1, self.data
        for i in range(self._first, len(d) // w):
            yield tuple(d[i * w:(i + 1) * w])

    def append(self, t_us: int, values: tuple[float, ...]) -> None:
        """A new row at ``t_us`` (the newest), then the rows older than ``span_us`` before it go."""
        self.data.append(t_us)
        self.data.extend(values)
        self.prune(t_us)

    def extend_bytes(self, rows: bytes, t_us: int) -> None:
        """Rows packed as doubles (a C batch's), then the pruning :meth:`append` does, as of ``t_us``."""
        self.data.frombytes(rows)
        self.prune(t_us)

    def prune(self, t_us: int) -> None:
        """Drop the rows stamped before ``t_us - span_us``."""
        w, d = self.width + 1, self.data
        cut = t_us - self.span_us
        first, n = self._first, len(d) // w
        while first < n and d[first * w] < cut:
            first += 1
        if first >= COMPACT_ROWS:
            del d[:first * w]
            first = 0
        self._first = first

    def at_or_before(self, t_us: float) -> tuple[float, ...]:
        """The newest row stamped at or before ``t_us``, or the oldest row if none is (IndexError
        when empty)."""
        w, d = self.width + 1, self.data
        n = len(d) // w
        first = self._first
        if first >= n:
            raise IndexError("History.at_or_before: no rows")
        best = first
        for i in range(first + 1, n):
            if d[i * w] > t_us:
                break
            best = i
        return tuple(d[best * w:(best + 1) * w])
