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
def thesis_vehicle():
    """The shipped vehicle with the study's recoil model."""
    return load_vehicle("thesis").vehicle
