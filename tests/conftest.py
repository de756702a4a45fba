"""Shared fixtures."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

# tests/ itself on the path, for the shared helpers (helpers.mavproxy).
sys.path.insert(0, str(Path(__file__).resolve().parent))

from sitl.config import load_vehicle


@pytest.fixture(scope="session")
def default_vehicle():
    """The shipped default vehicle's physics."""
    return load_vehicle("default").vehicle


@pytest.fixture(scope="session")
def frictionless_vehicle():
    """The default vehicle with its airframe and rotor drag off: the rigid body alone."""
    from dataclasses import replace

    from sitl.physics.vehicle_params import AeroParams
    return replace(load_vehicle("default").vehicle, aero=AeroParams())


@pytest.fixture(scope="session")
def thesis_vehicle():
    """The shipped vehicle with the study's recoil model."""
    return load_vehicle("thesis").vehicle


@pytest.fixture(scope="session", autouse=True)
def _private_state_home(tmp_path_factory):
    """Simulators the tests start keep their state files in a private folder, never the user's."""
    import os
    old = os.environ.get("XDG_STATE_HOME")
    os.environ["XDG_STATE_HOME"] = str(tmp_path_factory.mktemp("state-home"))
    yield
    if old is None:
        os.environ.pop("XDG_STATE_HOME", None)
    else:
        os.environ["XDG_STATE_HOME"] = old
