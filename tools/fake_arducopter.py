#!/usr/bin/env python3
"""Stand in for ArduCopter against ``sitl --backend ardupilot-json``: a check without the firmware.

Plays ArduPilot's side of the JSON SITL protocol exactly as ``libraries/SITL/SIM_JSON.cpp``
does (binary servo packets to udp 9002 + 10·N, one JSON state back per frame, a resend
when nothing comes back) with this project's own autopilot as the flight software. The
autopilot sees the vehicle only through the JSON replies (position, velocity, attitude,
gyro, battery: its "EKF" is the reply itself), and its motor throttles go out as SERVO1-4
PWM in ArduCopter's quad-X order. Like ArduPilot it is never told the rocket has gone: after
the launch its controllers fly a vehicle 20 % lighter than they think.

The flight: arm in GUIDED, take off to ``--alt``, hover, raise SERVO9 (the launcher) to
1900 µs, keep flying; then a JSON summary: the lockstep rate, the altitude held, what the
launch did and whether it recovered. Exit status 0 if it recovered, 1 if not, 2 for bad
arguments or no simulator answering.

  sitl --backend ardupilot-json &           # then:
  python tools/fake_arducopter.py --json
"""

from __future__ import annotations

import argparse
import json
import math
import socket
import struct
import sys
import time

from sitl.autopilot.autopilot import Autopilot
from sitl.autopilot.commander import Commander
from sitl.autopilot.launch_sequence import tilt_deg
from sitl.autopilot.modes import ModeId
from sitl.config import load_vehicle
from sitl.physics.battery import BatteryState
from sitl.physics.model import VehicleState
from sitl.runtime.simulation import DEFAULT_HOME

MAGIC_16 = 18458
RESEND_S = 1.0   # SIM_JSON.cpp resends the last servo packet after a second without a reply


def servo_packet(frame: int, rate_hz: int, pwm: list[int]) -> bytes:
    """``servo_packet_16``: magic, frame_rate, frame_count, pwm[16] (µs)."""
    return struct.pack("<HHI16H", MAGIC_16, rate_hz, frame, *pwm)


def state_of(doc: dict) -> VehicleState:
    """The JSON reply as the autopilot's state (landed: on the ground at home and still)."""
    pos, vel = tuple(doc["position"]), tuple(doc["velocity"])
    still = math.sqrt(sum(v * v for v in vel)) < 0.05
    return VehicleState(pos, vel, tuple(doc["quaternion"]), tuple(doc["imu"]["gyro"]),
                        landed=pos[2] > -0.02 and still)


class Link:
    """The UDP side ArduPilot has: send a frame, wait for its state, resend on silence."""

    def __init__(self, host: str, port: int, timeout_s: float) -> None:
        self.addr = (host, port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1" if host in ("127.0.0.1", "localhost") else "", 0))
        self.timeout_s = timeout_s
        self.resends = 0

    def exchange(self, packet: bytes) -> dict:
        deadline = time.monotonic() + self.timeout_s
        while True:
            self.sock.sendto(packet, self.addr)
            self.sock.settimeout(min(RESEND_S, max(deadline - time.monotonic(), 0.01)))
            try:
                data = self.sock.recv(65536)
            except (socket.timeout, ConnectionRefusedError):
                if time.monotonic() >= deadline:
                    raise TimeoutError(f"no JSON state from udp:{self.addr[0]}:{self.addr[1]} "
                                       f"in {self.timeout_s:g} s") from None
                self.resends += 1
                continue
            return json.loads(data.strip())


def fly(args: argparse.Namespace) -> dict:
    cfg = load_vehicle(args.vehicle)
    ap = Autopilot(cfg.vehicle, DEFAULT_HOME, param_overrides={"AHRS_EKF_TYPE": 10})
    cmd = Commander(ap)
    link = Link(args.host, 9002 + 10 * args.instance, args.timeout)
    pwm = [1000] * 4 + [1500] * 4 + [1000] + [1500] * 7   # SERVO9 (the launcher) low
    rate = args.rate
    frame = 0
    t_launch: float | None = None
    hover_alt: list[float] = []
    after: list[tuple[float, float, float, float]] = []   # t, alt, tilt, horizontal distance
    launch_pos: tuple[float, float, float] = (0.0, 0.0, 0.0)  # set with t_launch
    doc = link.exchange(servo_packet(frame, rate, pwm))
    t0_s = doc["timestamp"]
    wall0 = time.monotonic()
    armed = False
    end_s = args.hover + args.after
    while True:
        t_s = doc["timestamp"] - t0_s
        if t_s >= end_s:
            break
        state = state_of(doc)
        bat = doc.get("battery", {})
        throttle = ap.update(int(round(doc["timestamp"] * 1e6)), state,
                             BatteryState(0.0, bat.get("voltage", 0.0), bat.get("current", 0.0)))
        if not armed and t_s >= 0.5:
            ok = cmd.set_mode(ModeId.GUIDED).ok and cmd.arm().ok and cmd.takeoff(args.alt).ok
            if not ok:
                raise RuntimeError("the autopilot refused GUIDED, arming or the takeoff")
            armed = True
        if throttle is not None:
            ap.outputs.set_motors(throttle, ap.armed)
            pwm[:4] = ap.outputs.servo_us[:4]
        alt = -state.pos_ned_m[2]
        if t_launch is None and args.hover - 5.0 <= t_s:
            hover_alt.append(alt)
        if t_launch is None and t_s >= args.hover:
            pwm[8] = 1900   # SERVO9: the launcher fires
            t_launch, launch_pos = t_s, state.pos_ned_m
        elif t_launch is not None:
            d = math.hypot(state.pos_ned_m[0] - launch_pos[0], state.pos_ned_m[1] - launch_pos[1])
            after.append((t_s - t_launch, alt, tilt_deg(state.q_wxyz), d))
        frame += 1
        doc = link.exchange(servo_packet(frame, rate, pwm))
    wall_s = time.monotonic() - wall0
    if not after or t_launch is None:
        raise RuntimeError("the flight ended before the launch (raise --after or lower --hover)")
    launch_alt = hover_alt[-1]
    min_alt = min(a for _, a, _, _ in after)
    tail = [x for x in after if x[0] >= args.after - 3.0]
    recovered = all(abs(a - args.alt) < 1.0 and tilt < 5.0 and d < 2.0 for _, a, tilt, d in tail)
    return {
        "frames": frame, "frame_rate_hz": rate, "sim_s": round(t_s, 3), "wall_s": round(wall_s, 2),
        "frames_per_wall_s": round(frame / wall_s, 1), "resends": link.resends,
        "hover_alt_m": round(sum(hover_alt) / len(hover_alt), 3),
        "hover_alt_spread_m": round(max(hover_alt) - min(hover_alt), 3),
        "launch_t_s": round(t_launch, 3), "alt_loss_m": round(launch_alt - min_alt, 3),
        "max_tilt_deg": round(max(x[2] for x in after), 2), "max_drift_m": round(max(x[3] for x in after), 3),
        "final_alt_m": round(after[-1][1], 3), "final_drift_m": round(after[-1][3], 3),
        "recovered": recovered,
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--host", default="127.0.0.1", help="where sitl --backend ardupilot-json listens")
    p.add_argument("--instance", type=int, default=0, help="its --instance (port 9002 + 10·N)")
    p.add_argument("--vehicle", default="default", help="the vehicle the autopilot believes it flies")
    p.add_argument("--rate", type=int, default=400, help="frame rate (Hz; ArduCopter's loop rate)")
    p.add_argument("--alt", type=float, default=50.0, help="hover altitude (m)")
    p.add_argument("--hover", type=float, default=30.0,
                   help="simulated seconds before the launch (the climb to 50 m takes about 20)")
    p.add_argument("--after", type=float, default=12.0, help="simulated seconds after the launch")
    p.add_argument("--timeout", type=float, default=10.0, help="give up after this long without a reply (s)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    args = p.parse_args(argv)
    if not 50 <= args.rate <= 10000 or not 5.0 <= args.alt <= 500.0 or args.hover < 10.0 or args.after < 4.0:
        p.error("--rate 50..10000, --alt 5..500, --hover >= 10, --after >= 4")
    try:
        out = fly(args)
    except (TimeoutError, RuntimeError) as exc:
        print(f"fake_arducopter: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"{out['frames']} frames at {out['frame_rate_hz']} Hz in {out['wall_s']} s "
              f"({out['frames_per_wall_s']:.0f} frames per wall second); hover {out['hover_alt_m']:.2f} m; "
              f"launch at {out['launch_t_s']:.1f} s: lost {out['alt_loss_m']:.2f} m, "
              f"tilt {out['max_tilt_deg']:.1f} deg, "
              f"drift {out['max_drift_m']:.2f} m; {'recovered' if out['recovered'] else 'NOT recovered'}")
    return 0 if out["recovered"] else 1


if __name__ == "__main__":
    sys.exit(main())
