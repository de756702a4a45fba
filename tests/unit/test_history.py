"""sitl.core.history: the short past the GPS delay line and the estimator keep, against a deque."""

from __future__ import annotations

import random
from array import array
from collections import deque

import pytest

from sitl.core import history
from sitl.core.history import History


def _deque_lookup(rows: deque, t: float) -> tuple:
    """What the delay line did before History: the newest row at or before t, else the oldest."""
    entry = rows[0]
    for e in rows:
        if e[0] > t:
            break
        entry = e
    return entry


def test_history_keeps_and_finds_what_a_pruned_deque_does(monkeypatch):
    monkeypatch.setattr(history, "COMPACT_ROWS", 50)  # compact often, so that it is exercised
    rng = random.Random(3)
    h, ref = History(2, 600_000), deque()
    t = 0
    for _ in range(3000):
        t += rng.choice((2000, 3000))
        row = (rng.random(), rng.random())
        h.append(t, row)
        ref.append((float(t), *row))
        while ref[0][0] < t - 600_000:
            ref.popleft()
        assert len(h) == len(ref)
        q = t - rng.randrange(0, 700_000)
        assert h.at_or_before(q) == _deque_lookup(ref, q)
    assert list(h) == list(ref)


def test_rows_from_c_as_bytes_are_the_rows_appended_one_by_one():
    a, b = History(3, 10_000), History(3, 10_000)
    rows = [(float(t), t * 0.5, -t * 1e-3, 7.0) for t in range(0, 30_000, 2500)]
    for r in rows:
        a.append(int(r[0]), r[1:])
    b.extend_bytes(array("d", [v for r in rows for v in r]).tobytes(), int(rows[-1][0]))
    assert list(a) == list(b) and len(a) == 5  # 20 000 .. 30 000 µs kept


def test_an_empty_history_has_no_row():
    h = History(1, 1.0)
    with pytest.raises(IndexError):
        h.at_or_before(0)
    h.append(5, (1.0,))
    h.clear()
    assert len(h) == 0 and list(h) == []
