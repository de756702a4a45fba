"""What the study tools share (``tools/dispersion.py``, ``tools/launch_envelope.py``): their cluster
options, the check that the ``study`` extra is installed, and opening a study with its vehicle and
results directory.  Each problem is printed for people, prefixed with the tool's name, and the tool
exits with status 2; nothing here raises for a user's mistake."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path
from typing import Any, Callable


def add_cluster_options(ap: argparse.ArgumentParser) -> None:
    """``--out DIR``, ``--workers N`` and ``--scheduler ADDRESS``."""
    ap.add_argument("--out", type=Path, required=True, metavar="DIR", help="results directory")
    ap.add_argument("--workers", type=int, default=None, help="local workers (default: one per core)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="an existing Dask scheduler (tcp://HOST:PORT) instead of a local cluster")


def check_cluster_options(ap: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """Refuse (argparse's error, exit 2) a worker count out of range, or workers with a scheduler."""
    if args.workers is not None and not 1 <= args.workers <= 256:
        ap.error("--workers must be 1..256")
    if args.workers is not None and args.scheduler is not None:
        ap.error("--workers is for the local cluster; a --scheduler has its own workers")


def study_extra_missing(prog: str, *more: str) -> bool:
    """True (and says what to install) when Dask, pyarrow or one of the ``more`` modules is missing."""
    for name in ("dask.distributed", "pyarrow", *more):
        try:
            importlib.import_module(name)
        except ImportError as exc:
            print(f"{prog}: {exc.name} is missing: pip install -e '.[study]'", file=sys.stderr)
            return True
    return False


def open_study(prog: str, study_path: Path, out: Path, runs: int | None = None,
               check: Callable[[Any], str | None] | None = None) -> tuple[Any, Any, Any] | None:
    """The study, its vehicle and its opened results directory (:class:`~sitl.study.store.ResultStore`);
    None, with the reason printed, for a bad study or vehicle file, what ``check(study)`` says is wrong
    with it for this tool (before the directory is made), or a directory holding another study."""
    from sitl.config import load_vehicle
    from sitl.config.loader import resolve_vehicle_path
    from sitl.errors import ConfigError
    from sitl.study.spec import StudyError, load_study
    from sitl.study.store import ResultStore, StoreError

    try:
        study = load_study(study_path, runs)
        cfg = load_vehicle(resolve_vehicle_path(study.vehicle, study_path.resolve().parent))
    except (StudyError, ConfigError) as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return None
    problem = check(study) if check is not None else None
    if problem is not None:
        print(f"{prog}: {study_path}: {problem}", file=sys.stderr)
        return None
    store = ResultStore(out, study)
    try:
        store.open()
    except StoreError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return None
    return study, cfg, store
