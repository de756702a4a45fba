"""Our own small MAVLink link beside ArduPilot's: the launcher and the rocket.

Under ``--backend ardupilot-json`` ArduPilot is the vehicle's autopilot and speaks
for it (system 1 + N). What ArduPilot does not know of, the launcher, the rocket,
the energy and the launch report, is spoken by the rocket's system,
``101 + N`` (component 1, ``MAV_TYPE_ROCKET``), on a link of its own (by default to
the ground-station port ``udp:127.0.0.1:14550 + 10·N``, where ArduPilot's MAVProxy
``--out`` also sends, so one ground station sees both systems):

* HEARTBEAT at 1 Hz (``MAV_STATE_STANDBY`` while loaded, ``ACTIVE`` in flight);
* GLOBAL_POSITION_INT at 10 Hz: the rocket where it is (on the vehicle while loaded);
* the energy NAMED_VALUE_FLOATs (``E_KIN`` … ``E_SPEC``) at 2 Hz;
* the simulation's STATUSTEXTs (the launcher firing, the launch, a crash) and the
  launch report (``LR_*``, as on the main link) at the launch and when it is final;
* ``COMMAND_LONG`` to system ``101 + N``: ``MAV_CMD_USER_1`` launches at param1 m/s
  (0 or NaN: the configured motor, or ``LNCH_VEL``), answered with COMMAND_ACK
  (ACCEPTED, or DENIED with a STATUSTEXT saying why); ``MAV_CMD_USER_2`` resets the
  scenario (param1 0 the current one, 1 ``ground``, 2 ``hover50``), which ArduPilot
  sees as its physics' timestamp going back; any other command is UNSUPPORTED.
  Messages for other systems are not ours.

Every period is simulated time: the physics moves only when ArduPilot sends a frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from sitl.autopilot.events import (
    LaunchEvent,
    LaunchReportComplete,
    Severity,
    StatusText,
)
from sitl.mavlink.dialect import MAV, MAV_CMD_RESET
from sitl.mavlink.encoders.rocket_messages import rocket_heartbeat, rocket_position
from sitl.mavlink.encoders.system import energy_messages
from sitl.mavlink.link import Link
from sitl.mavlink.services.service import statustext
from sitl.mavlink.services.command import RESET_SCENARIOS
from sitl.mavlink.services.event_messages import launch_report_messages
from sitl.runtime.simulation import Simulation

HEARTBEAT_US = 1_000_000
POSITION_US = 100_000
ENERGY_US = 500_000


@dataclass(frozen=True, slots=True)
class _Stamp:
    """What :func:`launch_report_messages` needs of a context: the boot time."""

    time_boot_ms: int


class SideLink:
    """The rocket's system on its own link (see the module docstring); no sockets of its own."""

    def __init__(self, sim: Simulation, link: Link, sysid: int,
                 on_text: Callable[[str], None] | None = None,
                 reset: Callable[[str | None], None] | None = None) -> None:
        self.sim = sim
        #: the scenario reset (the JSON backend's, which also restarts its frame time); None: refused
        self._reset = reset
        #: called with each STATUSTEXT's text too (the CLI prints them for the person at the console)
        self.on_text = on_text
        self.link = link
        self.sysid = sysid
        self._due = {"hb": 0, "pos": 0, "energy": 0}
        self._chunk = 0
        self.launches = 0

    def poll(self) -> int:
        """Handle what is waiting on the link; returns the number of messages read."""
        msgs = self.link.receive(self.sim.t_us)
        for msg, addr in msgs:
            if msg.get_type() == "COMMAND_LONG" and msg.target_system == self.sysid:
                self._command(msg, addr)
        return len(msgs)

    def _command(self, m: Any, addr: Any) -> None:
        if m.command == MAV_CMD_RESET and self._reset is not None:
            code = float(m.param1)
            if not math.isfinite(code) or code not in RESET_SCENARIOS:
                self._ack(m, MAV.MAV_RESULT_DENIED, addr)
                self.status(f"reset: unknown scenario code {code:g} (0 current, 1 ground, 2 hover50)",
                            Severity.WARNING)
                return
            self._reset(RESET_SCENARIOS[int(code)])
            self._due = dict.fromkeys(self._due, self.sim.t_us)
            self._ack(m, MAV.MAV_RESULT_ACCEPTED, addr)
            self.status(f"Reset to scenario {self.sim.scenario.name}", Severity.NOTICE)
            return
        if m.command != MAV.MAV_CMD_USER_1:
            self._ack(m, MAV.MAV_RESULT_UNSUPPORTED, addr)
            return
        speed = float(m.param1)
        if not math.isfinite(speed) or speed == 0.0:
            # As the servo trigger fires it: the motor, or LNCH_VEL (the vehicle file's default velocity).
            speed = 0.0 if self.sim.vehicle.rocket.motor is not None else self.sim.launcher.velocity_mps
        out = self.sim.launch(speed)
        self._ack(m, MAV.MAV_RESULT_ACCEPTED if out.accepted else MAV.MAV_RESULT_DENIED, addr)
        self.tick()   # the refusal's STATUSTEXT or the launch report, at once

    def _ack(self, m: Any, result: int, addr: Any) -> None:
        self._send(MAV.MAVLink_command_ack_message(m.command, result, 0, 0, m.get_srcSystem(),
                                                   m.get_srcComponent()), addr)

    def _send(self, msg: Any, addr: Any = None) -> None:
        self.link.send(msg, addr, self.sim.t_us, sysid=self.sysid)

    def due(self, t_us: int) -> bool:
        """Something to send at ``t_us``: a period come round, or an event waiting (a cheap test,
        asked every frame)."""
        d = self._due
        return t_us >= d["hb"] or t_us >= d["pos"] or t_us >= d["energy"] or bool(self.sim.events)

    def tick(self) -> None:
        """Send what is due at the simulation's time, and its events."""
        sim, t = self.sim, self.sim.t_us
        stamp = _Stamp((t // 1000) & 0xFFFFFFFF)
        for ev in sim.drain_events():
            if isinstance(ev, StatusText):
                self._chunk = (self._chunk + 1) % 65536
                for m in statustext(ev.severity, ev.text, self._chunk):
                    self._send(m)
                if self.on_text is not None:
                    self.on_text(ev.text)
            elif isinstance(ev, (LaunchEvent, LaunchReportComplete)):
                self.launches += isinstance(ev, LaunchEvent)
                for m in launch_report_messages(stamp, ev.report):
                    self._send(m)
        due = self._due
        if t >= due["hb"]:
            due["hb"] = t + HEARTBEAT_US
            self._send(rocket_heartbeat(sim.rocket is not None and sim.rocket.in_flight))
        if t >= due["pos"]:
            due["pos"] = t + POSITION_US
            r = sim.rocket
            if r is not None:
                pos, vel = r.pos_ned_m, (r.vel_ned_mps if r.in_flight else (0.0, 0.0, 0.0))
            else:   # on the vehicle (or in its tube)
                pos, vel = sim.state.pos_ned_m, sim.state.vel_ned_mps
            self._send(rocket_position(stamp.time_boot_ms, sim.sensors.local, pos, vel, -pos[2]))
        if t >= due["energy"]:
            due["energy"] = t + ENERGY_US
            for m in energy_messages(stamp, sim.energy()):
                self._send(m)

    def status(self, text: str, severity: int = Severity.INFO) -> None:
        """A STATUSTEXT from the rocket's system now."""
        for m in statustext(severity, text):
            self._send(m)
