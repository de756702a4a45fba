"""A MAVLink SITL simulator of a quadcopter that launches a rocket.

Public entry points:

* :func:`load_vehicle`: a vehicle YAML file (or a shipped name) → physics and parameters;
* :class:`Simulation`: the socket-free simulation a script or test steps.
"""

from sitl.config import load_vehicle
from sitl.runtime.simulation import Simulation

__all__ = ["Simulation", "load_vehicle", "__version__"]
__version__ = "0.1.0"
