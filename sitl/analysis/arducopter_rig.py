"""The real ArduCopter on our physics, wired up: the JSON backend, the firmware, a ground station.

:class:`ArduCopterOnOurPhysics` starts ``sitl --backend ardupilot-json --instance N`` (its side
link to a free loopback port, watched by a :class:`~sitl.analysis.guided_launch.LinkWatcher`)
and ``arducopter --model JSON:127.0.0.1 -I N`` (its MAVLink to another free port, a
:class:`~sitl.mavlink.client.VehicleClient` on it), with our home, so that ArduPilot's GPS and
the rocket's positions agree.  ArduCopter is system 1 whatever ``-I`` is; the rocket is 101 + N.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from sitl.analysis.guided_launch import FlightResult, LinkWatcher
from sitl.backends.arducopter import ROCKET_QUAD_PARM, ArduCopterSitl, JsonPhysics, json_port
from sitl.mavlink.client import VehicleClient, free_udp_port
from sitl.mavlink.dialect import ROCKET_SYSID_OFFSET
from sitl.runtime.simulation import DEFAULT_HOME

#: ArduCopter's system id (``-I`` moves ports, not the id)
ARDUCOPTER_SYSID = 1


def home_arg(lat_deg: float = DEFAULT_HOME.lat_deg, lon_deg: float = DEFAULT_HOME.lon_deg,
             alt_m: float = DEFAULT_HOME.alt_m, yaw_deg: float = 0.0) -> str:
    """ArduPilot's ``--home`` for our home (the simulator's default unless given)."""
    return f"{lat_deg:.7f},{lon_deg:.7f},{alt_m:g},{yaw_deg:g}"


class ArduCopterOnOurPhysics:
    """One ArduCopter flying one JSON backend (see the module docstring); a context manager."""

    def __init__(self, binary: Path, copter_parm: Path | None, instance: int = 0, speedup: float = 20.0,
                 physics_args: Sequence[str] = ("--scenario", "ground"),
                 extra_defaults: Sequence[Path] = (), arducopter_args: Sequence[str] = ()) -> None:
        self.instance = instance
        self.side_port = free_udp_port()
        self.mavlink_port = free_udp_port()
        self.json_port = json_port(instance)
        self.rocket_sysid = 1 + instance + ROCKET_SYSID_OFFSET
        defaults = [p for p in (copter_parm, ROCKET_QUAD_PARM, *extra_defaults) if p is not None]
        self.physics = JsonPhysics(instance, self.side_port, list(physics_args))
        self.firmware = ArduCopterSitl(binary, self.mavlink_port, instance=instance, defaults=defaults,
                                       speedup=speedup, home=home_arg(), extra_args=list(arducopter_args))
        self.watcher: LinkWatcher | None = None
        self.client: VehicleClient | None = None
        self.physics_console = ""

    def start(self) -> "ArduCopterOnOurPhysics":
        # Listen first (both ports), then the physics (it must be there when ArduPilot's first frame comes).
        self.watcher = LinkWatcher(f"udpin:127.0.0.1:{self.side_port}", self.rocket_sysid)
        self.watcher.start()
        self.client = VehicleClient(f"udpin:127.0.0.1:{self.mavlink_port}", target_system=ARDUCOPTER_SYSID)
        self.physics.start()
        self.firmware.start()
        try:
            self.client.wait_heartbeat(30.0)   # and it has our address (udpin answers the last sender)
        except Exception:
            raise RuntimeError("ArduCopter sent no heartbeat:\n" + self.diagnostics()) from None
        return self

    def diagnostics(self) -> str:
        """ArduCopter's console and our backend's, for a failure's message."""
        return (f"--- ArduCopter's console (last lines) ---\n{self.firmware.console_tail()}\n"
                f"--- sitl --backend ardupilot-json ---\n{self.physics.console()[-3000:]}")

    def summary(self, r: FlightResult) -> str:
        """One paragraph for a person."""
        rep = self.watcher.report if self.watcher is not None else {}
        return (f"ArduCopter -I{self.instance}: armed at {r.armed_at_s:.1f} s; hold {r.hold_horizontal_m:.2f} m / "
                f"{r.hold_vertical_m:.2f} m / {r.hold_max_tilt_deg:.2f} deg; after the launch altitude "
                f"{r.alt_min_after_m:.2f}-{r.alt_max_after_m:.2f} m, tilt {r.max_tilt_after_deg:.1f} deg; "
                f"report {dict(sorted(rep.items()))}")

    def stop(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        self.firmware.stop()
        self.physics_console = self.physics.stop()
        if self.watcher is not None:
            self.watcher.stop()

    def __enter__(self) -> "ArduCopterOnOurPhysics":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()
