"""Which engine runs each fast path: its compiled C twin, or the Python reference.

Each fast path has an optional C extension and one environment variable:

==============================  =======================================================
``SITL_KERNEL=python``          the physics step, the specific force, the rocket's coast
``SITL_CONTROL=python``         the control cascade's tick
``SITL_ESTIMATOR=python``       the estimator's prediction
``SITL_QUIET=python``           quiet flight's ticks and steps in one call
``SITL_ENGINES=python``         every one of them
==============================  =======================================================

``off`` means the same as ``python`` (``SITL_QUIET=off`` was its first spelling).  Anything
else, or nothing, runs the compiled twin where it is built.  A twin flies the same floats as its
reference (the tests compare them), so this chooses how fast, never what.
"""

from __future__ import annotations

import os

#: the values that force the Python reference
PYTHON = ("python", "off")
#: the fast paths, by the suffix of their variable
PATHS = ("KERNEL", "CONTROL", "ESTIMATOR", "QUIET")


def wants_compiled(path: str) -> bool:
    """Whether the fast path ``path`` (one of :data:`PATHS`) may use its compiled twin."""
    if path not in PATHS:
        raise ValueError(f"unknown fast path {path!r} (known: {', '.join(PATHS)})")
    for name in (f"SITL_{path}", "SITL_ENGINES"):
        if os.environ.get(name, "").strip().lower() in PYTHON:
            return False
    return True
