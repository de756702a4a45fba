"""Where the tests find the real ArduCopter SITL binary, and what they do without it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sitl.backends.arducopter import ENV_BINARY, copter_defaults, find_arducopter

ROOT = Path(__file__).resolve().parents[2]
#: beside the checkout on developer machines and in CI
SHARED_BINARY = ROOT.parent / "shared" / "ardupilot" / "arducopter"


def arducopter_or_skip() -> tuple[Path, Path | None]:
    """The binary and its copter.parm; skip without them (fail under ``CI=true``)."""
    binary = find_arducopter([SHARED_BINARY])
    if binary is None or not binary.is_file():
        why = (f"no ArduCopter SITL binary (${ENV_BINARY} unset, nothing at {SHARED_BINARY}, "
               f"none on PATH)")
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(why + "; CI=true, where it must be there")
        pytest.skip(why)
    defaults = copter_defaults(binary)
    if defaults is None and os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"no copter.parm beside {binary} (or $ARDUCOPTER_DEFAULTS)")
    return binary, defaults
