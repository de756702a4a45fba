"""Early stopping: a study point stops once its safe fraction is known well enough.

With ``stop_when: {ci_width: W}`` a point's batches run one after another, and
after each one the Wilson 95 % interval of the point's safe fraction
(:func:`sitl.study.summary.safe_statistics`) is measured: once it is no wider than
``W`` the point's remaining batches are not run.  Points whose answer is plain
(every launch safe, or none) stop after a few batches; points near the boundary
run up to the study's ``runs``.  Since each point's batches run in their order
and the rule looks only at that point's rows, which runs a point keeps does not
depend on the number of workers or on which finished first, and a resumed study
(its batches kept in the store) stops where an uninterrupted one would.
"""

from __future__ import annotations

from typing import Any

from sitl.study.spec import Study
from sitl.study.summary import safe_statistics

Batch = tuple[int, int, int]   # (point, first run, count)


def narrow_enough(rows: list[dict[str, Any]], ci_width: float) -> bool:
    """The rows' safe-fraction interval is no wider than ``ci_width`` (and some launch fired)."""
    s = safe_statistics(rows)
    lo, hi = s["safe_ci95"]
    return s["fired"] > 0 and hi - lo <= ci_width


class EarlyStop:
    """Which batch each point runs next (see the module docstring)."""

    def __init__(self, study: Study, batches: list[Batch]) -> None:
        assert study.stop_ci_width is not None
        self.width = study.stop_ci_width
        self._order: dict[int, list[Batch]] = {}
        for b in batches:
            self._order.setdefault(b[0], []).append(b)
        self._cursor = {p: 0 for p in self._order}
        self.rows: dict[int, list[dict[str, Any]]] = {p: [] for p in self._order}
        self.stopped: set[int] = set()

    def next_batch(self, point: int, kept: Any) -> Batch | None:
        """The point's next batch to run, after taking in the batches ``kept(point, first)`` already holds
        (their rows, or None); None once the point has stopped or run all its batches."""
        order = self._order[point]
        while point not in self.stopped and self._cursor[point] < len(order):
            if narrow_enough(self.rows[point], self.width):
                self.stopped.add(point)
                break
            batch = order[self._cursor[point]]
            rows = kept(batch[0], batch[1])
            if rows is None:
                return batch
            self.take(batch, rows)
        return None

    def take(self, batch: Batch, rows: list[dict[str, Any]]) -> None:
        """A batch finished with ``rows``: the point moves on."""
        point = batch[0]
        assert self._order[point][self._cursor[point]] == batch, "a point's batches run in order"
        self.rows[point].extend(rows)
        self._cursor[point] += 1

    def runs_used(self) -> dict[int, int]:
        """Runs each point has so far."""
        return {p: len(r) for p, r in self.rows.items()}
