"""Shared fixtures."""

from __future__ import annotations

import pytest

from sitl.config import load_vehicle


@pytest.fixture(scope="session")
def default_vehicle():
    """The shipped default vehicle's physics."""
    return load_vehicle("default").vehicle


@pytest.fixture(scope="session")
def thesis_vehicle():
    """The shipped vehicle with the study's recoil model."""
    return load_vehicle("thesis").vehicle
