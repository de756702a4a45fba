"""A long run: missions, launches and resets in a loop, memory and step time sampled.

Everything in one process, the whole stack (physics, autopilot, MAVLink services,
telemetry over UDP to a loopback sink), as fast as possible.  Each cycle:

1. ``ground`` → GUIDED, arm, the 40 m square mission in AUTO until it lands and disarms;
2. ``hover50`` → a momentum launch at 60 m/s, 20 s of recovery;
3. ``hover50`` → a thesis-model launch at 57.5 m/s with a 1 s window, 30 s.

Every simulated minute it samples the resident memory (``/proc/self/statm``)
and the wall time per simulated second.
"""

from __future__ import annotations

import os
import socket
import time
from dataclasses import dataclass, field
from typing import Any

from sitl.autopilot.mission.files import load_mission_file
from sitl.autopilot.modes import ModeId
from sitl.config import load_vehicle
from sitl.mavlink.link import Link
from sitl.mavlink.transport import UdpTransport
from sitl.mavlink.vehicle import MavlinkVehicle
from sitl.runtime.clock import AsFastAsPossibleClock, unix_time_s
from sitl.runtime.simulation import Simulation


def rss_mb() -> float:
    """Resident memory of this process (MB), Linux; 0 elsewhere."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 1e6
    except (OSError, ValueError):
        return 0.0


@dataclass
class SoakReport:
    sim_s: float = 0.0
    wall_s: float = 0.0
    cycles: int = 0
    missions_completed: int = 0
    launches: int = 0
    samples: list[tuple[float, float, float]] = field(default_factory=list)  # (sim s, RSS MB, µs/step)

    def summary(self) -> dict:
        rss = [s[1] for s in self.samples]
        us = [s[2] for s in self.samples]
        half = len(self.samples) // 2 or 1
        return {"sim_s": round(self.sim_s, 1), "wall_s": round(self.wall_s, 1), "cycles": self.cycles,
                "missions_completed": self.missions_completed, "launches": self.launches,
                "rss_mb_first": round(rss[0], 1) if rss else None, "rss_mb_last": round(rss[-1], 1) if rss else None,
                "rss_mb_max": round(max(rss), 1) if rss else None,
                "rss_mb_growth_second_half": round(rss[-1] - rss[half - 1], 2) if rss else None,
                "us_per_step_first_half": round(sum(us[:half]) / half, 2) if us else None,
                "us_per_step_second_half": round(sum(us[half:]) / max(1, len(us) - half), 2) if us else None}


def soak(sim_seconds: float, mission_path: str, sample_every_s: float = 60.0) -> SoakReport:
    vehicle = load_vehicle("default").vehicle
    sim = Simulation(vehicle)
    sink = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sink.bind(("127.0.0.1", 0))
    transport = UdpTransport(sink.getsockname())
    transport.open()
    clock = AsFastAsPossibleClock()
    endpoint = MavlinkVehicle(sim, [Link(transport, 1)], 1, clock.link_us, unix_time_s)
    mission = load_mission_file(mission_path)
    rep = SoakReport()
    t0_wall = time.monotonic()
    t0_sim = sim.t_us
    next_sample = sim.t_us + int(sample_every_s * 1e6)  # the first minute warms up the caches
    last_wall, last_steps = time.monotonic(), 0
    steps = 0

    def run(seconds: float, until=None) -> None:
        nonlocal steps, next_sample, last_wall, last_steps
        end = sim.t_us + int(seconds * 1e6)
        while sim.t_us < end and (sim.t_us - t0_sim) < sim_seconds * 1e6:
            if until is not None and steps % 50 == 0 and until():
                return
            if steps % 5 == 0:
                endpoint.poll()
                endpoint.flush()
            sim.step()
            steps += 1
            if sim.t_us >= next_sample:
                now = time.monotonic()
                per_step = (now - last_wall) / max(1, steps - last_steps) * 1e6
                rep.samples.append(((sim.t_us - t0_sim) * 1e-6, rss_mb(), per_step))
                last_wall, last_steps = now, steps
                next_sample = sim.t_us + int(sample_every_s * 1e6)

    try:
        while (sim.t_us - t0_sim) < sim_seconds * 1e6:
            sim.reset("ground")
            ap, cmd = sim.autopilot, sim.commands
            assert ap is not None and cmd is not None  # the soak flies the autopilot
            cmd.load_mission(mission)
            cmd.set_mode(ModeId.GUIDED)
            cmd.arm()
            if cmd.start_mission().ok:
                run(400.0, lambda ap=ap: not ap.armed)
                rep.missions_completed += int(not ap.armed and sim.state.landed)
            launches: tuple[tuple[str, dict[str, Any], float], ...] = (
                ("hover50", {}, 20.0), ("hover50", {"model": "thesis", "thesis_window_s": 1.0}, 30.0))
            for name, kwargs, hold in launches:
                sim.reset(name)
                run(0.5)
                if sim.launch(60.0 if not kwargs else 57.5, **kwargs).accepted:
                    rep.launches += 1
                run(hold)
            rep.cycles += 1
    finally:
        endpoint.close()
        sink.close()
    rep.sim_s = (sim.t_us - t0_sim) * 1e-6
    rep.wall_s = time.monotonic() - t0_wall
    return rep
