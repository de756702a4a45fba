"""A study's results directory: written as batches finish, resumable, refusing another study.

Layout of ``DIR``::

    study.json           the study's name and fingerprint (what the rows depend on)
    chunks/p<P>_r<R>.parquet   one finished batch (point P, runs from R), written atomically
    runs.parquet, runs.csv     every row, sorted by point and run (made by :meth:`ResultStore.assemble`)
    summary.json

A batch's file appears only once the batch is complete (written beside it, then
renamed), so a study killed at any moment keeps every finished batch and nothing
half-written; rerunning does only the batches whose files are missing, and since
a row is a function of the study and its indices alone, the rows are exactly
those of an uninterrupted study.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from sitl.study.spec import Study

FORMAT = "rocket-quad-sitl dispersion study"


class StoreError(RuntimeError):
    """The directory holds another study (or is unusable); nothing was changed."""


def _atomic_write(path: Path, write: Any) -> None:
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    os.replace(tmp, path)


class ResultStore:
    """The files of one study in ``root`` (see the module docstring)."""

    def __init__(self, root: Path, study: Study) -> None:
        self.root = Path(root)
        self.study = study
        self.chunks = self.root / "chunks"

    def open(self) -> None:
        """Create the directory, or check that it holds this study (StoreError if not)."""
        meta = self.root / "study.json"
        want = {"format": FORMAT, "name": self.study.name, "fingerprint": self.study.fingerprint()}
        if meta.exists():
            try:
                have = json.loads(meta.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise StoreError(f"{meta}: not a study record ({exc}); use another --out") from None
            if have.get("format") != FORMAT or have.get("fingerprint") != want["fingerprint"]:
                raise StoreError(f"{self.root} holds results of another study ({have.get('name', '?')!r}, "
                                 f"fingerprint {have.get('fingerprint', '?')}); this one is {self.study.name!r} "
                                 f"({want['fingerprint']}): use another --out")
        elif self.root.exists() and any(self.root.iterdir()):
            raise StoreError(f"{self.root} is not empty and holds no study: use another --out")
        self.chunks.mkdir(parents=True, exist_ok=True)
        if not meta.exists():
            _atomic_write(meta, lambda p: p.write_text(json.dumps(want, indent=1), encoding="utf-8"))

    def chunk_path(self, point: int, first: int) -> Path:
        return self.chunks / f"p{point}_r{first}.parquet"

    def batches(self) -> list[tuple[int, int, int]]:
        """Every batch of the study: (point, first run, count)."""
        s = self.study
        return [(p, first, min(s.batch, s.runs - first))
                for p in range(len(s.points())) for first in range(0, s.runs, s.batch)]

    def missing(self) -> list[tuple[int, int, int]]:
        """The batches without a finished file (what a resumed study still has to run)."""
        return [b for b in self.batches() if not self.chunk_path(b[0], b[1]).exists()]

    def read_batch(self, point: int, first: int) -> list[dict[str, Any]] | None:
        """A finished batch's rows (None: not finished)."""
        path = self.chunk_path(point, first)
        return pq.read_table(path).to_pylist() if path.exists() else None

    def write_batch(self, point: int, first: int, rows: list[dict[str, Any]]) -> None:
        """Keep a finished batch (atomically: a file appears whole or not at all)."""
        table = pa.Table.from_pylist(rows)
        _atomic_write(self.chunk_path(point, first), lambda p: pq.write_table(table, p))

    def rows(self) -> pa.Table | None:
        """Every finished row of the study's batches, sorted by point and run (None if none)."""
        files = [self.chunk_path(p, f) for p, f, _ in self.batches() if self.chunk_path(p, f).exists()]
        if not files:
            return None
        tables = [pq.read_table(f) for f in files]
        table = pa.concat_tables(tables, promote_options="default")
        return table.sort_by([("point", "ascending"), ("run", "ascending")])

    def assemble(self) -> pa.Table | None:
        """Write ``runs.parquet`` and ``runs.csv`` from the finished batches."""
        table = self.rows()
        if table is None:
            return None
        _atomic_write(self.root / "runs.parquet", lambda p: pq.write_table(table, p))
        _atomic_write(self.root / "runs.csv", lambda p: pacsv.write_csv(table, p))
        return table

    def write_summary(self, summary: dict[str, Any]) -> None:
        _atomic_write(self.root / "summary.json",
                      lambda p: p.write_text(json.dumps(summary, indent=1), encoding="utf-8"))
