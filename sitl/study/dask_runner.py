"""A study on Dask: batches of runs as tasks on a local cluster or a remote one.

The local cluster is one worker *process* per core with one thread each (the
simulation is pure Python plus small C kernels: threads would share one
interpreter lock).  ``scheduler`` names an existing cluster instead
(``tcp://HOST:8786``): its workers need this package installed, the same
version (``pip install 'rocket-quad-sitl[study]'``); the vehicle travels with
the task, so they need no files.

Results are kept as each batch finishes (:mod:`.store`); Ctrl-C cancels what is
left and keeps what finished.
"""

from __future__ import annotations

import logging
import os
import time
from typing import Any, Callable, NamedTuple

from sitl.config.loader import VehicleConfig
from sitl.runtime.engine_report import engine_report
from sitl.study.early_stop import EarlyStop
from sitl.study.runs import run_batch
from sitl.study.spec import Study
from sitl.study.store import ResultStore
from sitl.study.summary import point_summary

log = logging.getLogger(__name__)

#: How long a study waits for a remote cluster's first worker (s).
WORKER_WAIT_S = 60.0


class MixedEngines(RuntimeError):
    """The cluster's workers run different engines or builds: their runs would not be comparable."""


class StudyRun(NamedTuple):
    """What :func:`run_study` did: workers, runs done now, wall seconds, the engines that ran them."""

    workers: int
    runs_done: int
    wall_s: float
    engines: dict[str, str] | None


def check_engines(reports: dict[str, dict[str, str]]) -> dict[str, str]:
    """The one engine report every worker gave (MixedEngines naming the difference otherwise)."""
    distinct = {tuple(sorted(r.items())) for r in reports.values()}
    if len(distinct) > 1:
        lines = [f"  {w}: " + ", ".join(f"{k}={v}" for k, v in sorted(r.items())) for w, r in sorted(reports.items())]
        raise MixedEngines("the workers run different engines or builds (install the same build everywhere, "
                           "or force one with SITL_ENGINES=python):\n" + "\n".join(lines))
    return next(iter(reports.values())) if reports else {}


def local_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def warm_up() -> None:
    """On a worker: import the simulation and fly a moment of it (C extensions loaded, caches warm)."""
    from sitl.config import load_vehicle
    from sitl.runtime.simulation import Simulation

    Simulation(load_vehicle("default").vehicle, scenario="hover50").run_for(0.05)


def summarize(study: Study, table: Any, workers: int, wall_s: float, runs_done_now: int,
              engines: dict[str, str] | None = None) -> dict[str, Any]:
    """``summary.json``: the study's figures, the engines that ran it, and each point's statistics."""
    rows = table.to_pylist() if table is not None else []
    by_point: dict[int, list[dict[str, Any]]] = {}
    for r in rows:
        by_point.setdefault(r["point"], []).append(r)
    return {
        "name": study.name, "seed": study.seed, "fingerprint": study.fingerprint(), "workers": workers,
        "wall_s": wall_s, "runs_per_s": runs_done_now / wall_s if wall_s > 0 else None,
        "runs": study.runs, "completed": len(rows), "engines": engines,
        "points": [point_summary(p, fixed, study.runs, by_point.get(p, [])) for p, fixed in enumerate(study.points())],
    }


def run_study(study: Study, cfg: VehicleConfig, store: ResultStore, workers: int | None = None,
              scheduler: str | None = None,
              progress: Callable[[int, int], None] | None = None) -> StudyRun:
    """Run the missing batches (see :class:`StudyRun`).

    ``progress(done_now, count)`` is called as each batch is kept.  A
    KeyboardInterrupt cancels the rest (what finished is kept) and propagates.  Workers that run
    different engines or builds are refused (:class:`MixedEngines`) before any run.
    """
    import dask
    from dask.distributed import Client, LocalCluster, as_completed

    missing = store.missing()
    if not missing:
        return StudyRun(0, 0, 0.0, None)
    cluster = None
    if scheduler is None:
        n = workers or local_workers()
        # No dashboard, so no use for the workers' statistical profiler (it samples every thread's
        # stack every 10 ms, taking the interpreter lock from the simulation).
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.ERROR)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="20s")
    done = 0
    futures = []
    t0 = time.monotonic()
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)  # a cluster whose workers are still joining
        client.run(warm_up)  # the workers' imports are their start-up, not the study's time
        engines = check_engines(client.run(engine_report))
        n_workers = len(client.scheduler_info()["workers"])
        t0 = time.monotonic()  # from here: the study's own time, not the cluster's start-up
        study_f, cfg_f = client.scatter(study, broadcast=True), client.scatter(cfg, broadcast=True)
        fp = study.fingerprint()

        def submit(batch: tuple[int, int, int]) -> Any:
            p, first, count = batch
            fut = client.submit(run_batch, study_f, cfg_f, p, first, count, key=f"runs-{fp}-{p}-{first}-{count}")
            futures.append(fut)
            return fut

        plan = EarlyStop(study, store.batches()) if study.stop_ci_width is not None else None
        if plan is None:
            pending = as_completed([submit(b) for b in missing])
        else:   # each point's batches in order, until its interval is narrow enough (see .early_stop)
            first_jobs = [plan.next_batch(p, store.read_batch) for p in range(len(study.points()))]
            pending = as_completed([submit(b) for b in first_jobs if b is not None])
        for fut in pending:
            res = fut.result()
            store.write_batch(res["point"], res["first"], res["rows"])
            done += len(res["rows"])
            if progress is not None:
                progress(done, len(res["rows"]))
            if plan is not None:
                plan.take((res["point"], res["first"], len(res["rows"])), res["rows"])
                nxt = plan.next_batch(res["point"], store.read_batch)
                if nxt is not None:
                    pending.add(submit(nxt))
        n_workers = max(n_workers, len(client.scheduler_info()["workers"]))
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return StudyRun(n_workers, done, time.monotonic() - t0, engines)
