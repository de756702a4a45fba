"""Strict YAML vehicle files (the only YAML reader is :mod:`sitl.config.loader`)."""

from sitl.config.loader import VehicleConfig, load_vehicle, shipped_vehicles

__all__ = ["VehicleConfig", "load_vehicle", "shipped_vehicles"]
