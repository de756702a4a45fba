"""Which engines this process runs, and which build they come from: what a study records.

A twin flies the same floats as its reference on every machine whose build follows the rules of
:mod:`sitl.core.engines` (no fused multiply-adds, no libm ``hypot``), but a study that claims the
same ``runs.parquet`` on another cluster must be able to show which engines ran, and a cluster whose
workers differ is refused rather than mixed (:mod:`sitl.study.dask_runner`).
"""

from __future__ import annotations

import hashlib
import importlib
import platform
from pathlib import Path

#: fast path → (the module that chose its engine, the compiled extension it loads)
FAST_PATHS = {
    "kernel": ("sitl.physics.kernel", "sitl.physics._kernel"),
    "control": ("sitl.autopilot.control.compiled_cascade", "sitl.autopilot.control._cascade"),
    "estimator": ("sitl.autopilot.estimator_kernel", "sitl.autopilot._estimator"),
    "quiet": ("sitl.runtime.quiet", "sitl.runtime._quiet"),
}


def engine_report() -> dict[str, str]:
    """Each fast path's engine ("c" or "python"), and the identity of the build and interpreter.

    ``build`` is a digest of the compiled extensions in use (their files' bytes): two processes with
    the same digest run the same machine code.  ``"none"`` when every path runs in Python.
    """
    out: dict[str, str] = {}
    digest = hashlib.sha256()
    compiled = False
    for name, (chooser, extension) in FAST_PATHS.items():
        engine = str(importlib.import_module(chooser).ENGINE)
        out[name] = "c" if engine == "c" else "python"
        if out[name] == "c":
            compiled = True
            path = getattr(importlib.import_module(extension), "__file__", None)
            if path:
                digest.update(name.encode() + Path(path).read_bytes())
    out["build"] = digest.hexdigest()[:16] if compiled else "none"
    out["python"] = platform.python_version()
    out["machine"] = platform.machine()
    return out
