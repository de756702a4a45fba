"""How fast the real ArduCopter runs: on its own model, on our physics, and on no physics at all.

Each measurement starts ``arducopter`` as fast as it will go (``--speedup 1000``), asks for
SYSTEM_TIME, and times ``sim_s`` simulated seconds of it (from its first SYSTEM_TIME, so the
start-up is left out) against the wall clock, on the ground and disarmed (every one of its
loops still runs: EKF3, the controllers' idle, the scheduler):

* ``builtin``: ``--model quad``, ArduPilot's own multicopter physics in its process;
* ``json``: ``--model JSON`` on ``sitl --backend ardupilot-json`` (ours, another process,
  lockstep over UDP: a servo packet out, a JSON state back, every frame);
* ``null``: ``--model JSON`` on :func:`~sitl.backends.ardupilot_json.serve_null`, a responder
  with no physics: what the lockstep protocol costs ArduCopter by itself.
"""

from __future__ import annotations

import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sitl.backends.arducopter import ROCKET_QUAD_PARM, ArduCopterSitl, JsonPhysics, json_port
from sitl.mavlink.client import VehicleClient, free_udp_port
from sitl.mavlink.dialect import MAV


@dataclass(frozen=True)
class Speed:
    """Simulated seconds per wall second, and the frames our backend answered per wall second."""

    rtf: float
    frames_per_wall_s: float | None = None


def _time_it(client: VehicleClient, sim_s: float, timeout_s: float) -> float:
    client.wait_heartbeat(30.0)
    client.conn.mav.request_data_stream_send(client.target_system, client.target_component,
                                             MAV.MAV_DATA_STREAM_EXTRA3, 10, 1)   # SYSTEM_TIME
    first = client.recv("SYSTEM_TIME", 10.0)
    if first is None:
        raise RuntimeError("ArduCopter sent no SYSTEM_TIME")
    t0, ms0 = time.monotonic(), first.time_boot_ms
    end = t0 + timeout_s
    while time.monotonic() < end:
        m = client.recv("SYSTEM_TIME", 5.0)
        if m is not None and m.time_boot_ms - ms0 >= sim_s * 1000.0:
            return (m.time_boot_ms - ms0) * 1e-3 / (time.monotonic() - t0)
    raise RuntimeError(f"{sim_s:g} s of simulated time did not pass within {timeout_s:g} s")


def measure(kind: str, binary: Path, copter_parm: Path | None, sim_s: float = 60.0, instance: int = 9,
            timeout_s: float = 300.0) -> Speed:
    """ArduCopter's speed on ``kind`` ("builtin", "json" or "null"; see the module docstring)."""
    port = free_udp_port()
    defaults = [p for p in (copter_parm,) if p is not None]
    physics: JsonPhysics | None = None
    null: subprocess.Popen | None = None
    if kind == "builtin":
        model = "quad"
    elif kind in ("json", "null"):
        model = "JSON:127.0.0.1"
        defaults.append(ROCKET_QUAD_PARM)
        if kind == "json":
            physics = JsonPhysics(instance, free_udp_port(), ["--scenario", "ground"]).start()
        else:
            null = subprocess.Popen([sys.executable, "-c",
                                     "from sitl.backends.ardupilot_json import serve_null; "
                                     f"serve_null('127.0.0.1', {json_port(instance)})"])
            time.sleep(0.5)
    else:
        raise ValueError(f"unknown kind {kind!r}")
    firmware = ArduCopterSitl(binary, port, model=model, instance=instance, defaults=defaults, speedup=1000)
    client = VehicleClient(f"udpin:127.0.0.1:{port}")
    try:
        firmware.start()
        rtf = _time_it(client, sim_s, timeout_s)
    finally:
        client.close()
        firmware.stop()
        frames_per_s = None
        if physics is not None:
            frames_per_s = _frames_per_s(physics.stop())
        if null is not None:
            null.terminate()
            null.wait(5)
    return Speed(rtf, frames_per_s)


def _frames_per_s(console: str) -> float | None:
    """The backend's own count, from its last line ("N frames (F per wall second), ...")."""
    for line in reversed(console.splitlines()):
        if " per wall second" in line:
            return float(line.split("(")[1].split()[0])
    return None
