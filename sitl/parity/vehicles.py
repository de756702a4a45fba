"""The two vehicles a parity run talks to, each on private loopback ports.

* the reference: ArduCopter SITL on its own multicopter model (``--model quad``), with
  ArduPilot's ``copter.parm`` as ``sim_vehicle.py`` loads it, in a temporary directory;
* ours: ``sitl`` (``--scenario ground``, no state file), our built-in autopilot.

Both run at the same fixed speed-up and start on the ground, disarmed, at our home.  A
:class:`ParityVehicle` is what the probes see: a pymavlink client (as ground station 255/190,
QGroundControl's identity), the vehicle's name, and a way to stop it.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from sitl.analysis.arducopter_rig import home_arg
from sitl.backends.arducopter import ArduCopterSitl
from sitl.mavlink.client import Spawned, VehicleClient, free_udp_port, spawn_simulator

GCS_SYSID, GCS_COMPID = 255, 190
REFERENCE, OURS = "ArduCopter", "ours"

log = logging.getLogger(__name__)


@dataclass
class ParityVehicle:
    """One vehicle under test."""

    name: str
    client: VehicleClient
    speedup: float
    #: stops the process; returns how many handler errors it logged (None: not ours to count)
    _stop: Callable[[], int | None]
    console: Callable[[], str]
    #: the vehicle's process still runs
    alive: Callable[[], bool] = lambda: True

    def stop(self) -> int | None:
        """Stop it; the handler errors our simulator logged (None for ArduCopter)."""
        self.client.close()
        return self._stop()


def start_reference(binary: Path, copter_parm: Path | None, speedup: float = 10.0,
                    instance: int = 17) -> ParityVehicle:
    """ArduCopter SITL on its own model (see the module docstring)."""
    port = free_udp_port()
    fw = ArduCopterSitl(binary, port, model="quad", instance=instance,
                        defaults=[copter_parm] if copter_parm is not None else [], speedup=speedup,
                        home=home_arg()).start()
    client = VehicleClient(f"udpin:127.0.0.1:{port}", GCS_SYSID, GCS_COMPID)
    try:
        client.wait_heartbeat(30.0)
    except Exception:
        tail = fw.console_tail()
        fw.stop()
        raise RuntimeError(f"ArduCopter sent no heartbeat:\n{tail}") from None
    def stop() -> None:
        fw.stop()

    return ParityVehicle(REFERENCE, client, speedup, stop, fw.console_tail, fw.running)


def start_ours(speedup: float = 10.0, extra_args: tuple[str, ...] = ()) -> ParityVehicle:
    """``sitl`` on the ground at the same speed-up (see the module docstring)."""
    sp: Spawned = spawn_simulator(["--scenario", "ground", *extra_args], speedup=f"{speedup:g}")
    client = VehicleClient(sp.url, GCS_SYSID, GCS_COMPID)
    try:
        client.wait_heartbeat(30.0)
    except Exception:
        sp.stop()
        raise

    def stop() -> int:
        sp.stop()
        errors = sp.handler_errors()  # every probe, bad ones too, must be answered without one
        if errors:
            log.warning("sitl logged %d handler error(s):\n%s", errors, sp.stderr_text()[-4000:])
        sp.discard_log()
        return errors

    return ParityVehicle(OURS, client, speedup, stop, lambda: sp.stderr_text()[-4000:],
                         lambda: sp.process.poll() is None)
