"""Dependency-free vocabulary shared by all layers: frames and geodesy."""
