#!/usr/bin/env python3
"""The rocket alone, from a rail on the ground: for checking against other rocket simulators.

  python tools/rocket_flight.py --motor sitl/config/motors/Cesaroni_J360.eng --dry-mass-kg 1.5 \\
      --diameter-m 0.054 --cd 0.5 --rail-length-m 1.5 --elevation-deg 85 --json
  python tools/rocket_flight.py ... --plot docs/img
  python tools/rocket_flight.py --drone j360 --plot docs/img     # from the vehicle, hovering at 50 m

3-DOF (see sitl.physics.rocket_flight): thrust along the air-relative velocity
once off the rail, drag ½ ρ C_d A v² with ISA density, gravity; no wind unless
--wind-mps/--wind-from-deg.  Prints apogee, its time, the largest speed and
Mach, the rail exit speed, burnout and flight times and the impact range.
Exit status 2 for bad arguments or a bad motor file.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from sitl.physics.motor import MotorError, load_eng
from sitl.physics.rocket_flight import RocketBody, fly_from_ground
from sitl.physics.wind import wind_vector_ned


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return v


def drone_launch(vehicle: str, plot: Path | None, as_json: bool) -> int:
    """The vehicle file's motor fired from hover50 (the Simulation API): the rocket's path and the vehicle's."""
    from sitl.config import load_vehicle
    from sitl.errors import ConfigError
    from sitl.runtime.simulation import Simulation

    try:
        cfg = load_vehicle(vehicle)
    except ConfigError as exc:
        print(f"rocket_flight: {exc}", file=sys.stderr)
        return 2
    if cfg.vehicle.rocket.motor is None:
        print(f"rocket_flight: {cfg.source} has no rocket.motor", file=sys.stderr)
        return 2
    sim = Simulation(cfg.vehicle, scenario="hover50", param_overrides=cfg.param_overrides, seed=1)
    sim.run_for(2.0)
    out = sim.launch(0.0)
    if not out.accepted:
        print(f"rocket_flight: launch refused: {out.reason}", file=sys.stderr)
        return 1
    r = out.report
    assert r is not None  # an accepted launch has its report
    p0 = sim.state.pos_ned_m
    rocket_path: list[tuple[float, float]] = []
    vehicle_path: list[tuple[float, float, float]] = []
    while not r.complete and sim.t_s < 600:
        sim.run_for(0.01)
        if sim.rocket is not None and sim.rocket.in_flight:
            rp = sim.rocket.pos_ned_m
            rocket_path.append((math.hypot(rp[0] - p0[0], rp[1] - p0[1]), -rp[2]))
        if len(vehicle_path) < 500:
            s = sim.state
            vehicle_path.append((len(vehicle_path) * 0.01, math.dist(s.pos_ned_m, p0),
                                 math.degrees(abs(s.euler_rad()[1]))))
    summary = {"tube_exit_speed_mps": r.rocket_speed_mps, "tube_time_s": r.tube_exit_s,
               "tube_peak_thrust_n": r.tube_peak_thrust_n, "vehicle_impulse_ns": r.launcher_impulse_ns,
               "vehicle_recoil_mps": r.quad_speed_mps, "vehicle_max_pitch_change_deg": r.max_pitch_excursion_deg,
               "vehicle_alt_loss_m": r.max_altitude_loss_m, "vehicle_recovery_s": r.recovery_time_s,
               "rocket_apogee_m": r.rocket_apogee_m, "rocket_max_speed_mps": r.rocket_max_speed_mps,
               "rocket_max_mach": r.rocket_max_mach, "rocket_flight_time_s": r.rocket_flight_time_s,
               "rocket_impact_ned_m": r.rocket_impact_ned_m, "rocket_range_m": r.rocket_range_m}
    print(f"{cfg.name}: {cfg.vehicle.rocket.motor.designation} fired from the 50 m hover: "
          f"out of the tube at {r.rocket_speed_mps:.1f} m/s after {(r.tube_exit_s or 0.0) * 1000:.0f} ms; the vehicle "
          f"felt {r.launcher_impulse_ns:.2f} N·s ({r.quad_speed_mps:.2f} m/s), "
          f"pitched {r.max_pitch_excursion_deg:.1f}°, "
          f"lost {r.max_altitude_loss_m:.2f} m; the rocket reached {r.rocket_apogee_m:.0f} m at up to "
          f"{r.rocket_max_speed_mps:.0f} m/s (Mach {r.rocket_max_mach:.2f}) and landed {r.rocket_range_m:.0f} m away "
          f"after {r.rocket_flight_time_s:.1f} s")
    if plot is not None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        plot.mkdir(parents=True, exist_ok=True)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4), dpi=90)
        a1.plot([x for x, _ in rocket_path], [h for _, h in rocket_path])
        a1.plot([0], [-p0[2]], "k^", label="the vehicle, 50 m")
        a1.set_xlabel("range (m)")
        a1.set_ylabel("height above home (m)")
        a1.set_title(f"{cfg.vehicle.rocket.motor.designation} from the hover: the rocket")
        a1.legend()
        a2.plot([t for t, _, _ in vehicle_path], [d * 100 for _, d, _ in vehicle_path],
                label="distance from launch point (cm)")
        a2.plot([t for t, _, _ in vehicle_path], [p for _, _, p in vehicle_path], label="|pitch| (deg)")
        a2.set_xlabel("time after ignition (s)")
        a2.set_title("the vehicle")
        a2.legend()
        for a in (a1, a2):
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        path = plot / f"drone_launch_{cfg.name}.png"
        fig.savefig(path)
        print(f"wrote {path}")
    if as_json:
        print(json.dumps(summary))
    return 0


def _cd_table(text: str) -> tuple[tuple[float, float], ...]:
    """``0:0.45,0.9:0.5,1.2:0.7`` → ((0.0, 0.45), (0.9, 0.5), (1.2, 0.7)); Mach increasing, C_d >= 0."""
    rows: list[tuple[float, float]] = []
    try:
        for item in text.split(","):
            m, _, cd = item.partition(":")
            rows.append((float(m), float(cd)))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected MACH:CD,MACH:CD,..., got {text!r}") from None
    if not rows or any(not (math.isfinite(m) and math.isfinite(c) and m >= 0 and c >= 0) for m, c in rows) \
            or any(b[0] <= a[0] for a, b in zip(rows, rows[1:])):
        raise argparse.ArgumentTypeError(f"{text!r}: Mach numbers must increase from 0 or more, C_d >= 0")
    return tuple(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--drone", default=None, metavar="VEHICLE",
                    help="fire this vehicle file's motor from hover50 instead (the other options are then unused)")
    ap.add_argument("--motor", type=Path, help="RASP .eng thrust curve")
    ap.add_argument("--dry-mass-kg", type=_positive, help="the rocket without its motor")
    ap.add_argument("--diameter-m", type=_positive)
    ap.add_argument("--cd", type=_positive, help="drag coefficient (on the body's cross-section)")
    ap.add_argument("--cd-mach", type=_cd_table, default=(), metavar="M:CD,M:CD,...",
                    help="the drag coefficient against Mach instead of --cd (linear between, held beyond)")
    ap.add_argument("--rail-length-m", type=_positive)
    ap.add_argument("--elevation-deg", type=float, help="rail elevation above the horizon")
    ap.add_argument("--heading-deg", type=float, default=0.0, help="rail heading (true, default 0: north)")
    ap.add_argument("--friction", type=float, default=0.0, help="rail friction coefficient (default 0)")
    ap.add_argument("--wind-mps", type=float, default=0.0, help="steady wind speed (default 0)")
    ap.add_argument("--wind-from-deg", type=float, default=0.0, help="where the wind comes from (true)")
    ap.add_argument("--dt", type=_positive, default=0.001, help="integration step, s (default 0.001)")
    ap.add_argument("--json", action="store_true", help="print one JSON object on the last line")
    ap.add_argument("--plot", type=Path, default=None, metavar="DIR", help="trajectory and thrust curve PNGs")
    args = ap.parse_args(argv)
    if args.drone is not None:
        return drone_launch(args.drone, args.plot, args.json)
    if args.cd is None and args.cd_mach:
        args.cd = args.cd_mach[0][1]
    missing = [n for n in ("motor", "dry_mass_kg", "diameter_m", "cd", "rail_length_m", "elevation_deg")
               if getattr(args, n) is None]
    if missing:
        ap.error("needs " + ", ".join("--" + n.replace("_", "-") for n in missing) + " (or --drone VEHICLE)")
    if not -90.0 < args.elevation_deg <= 90.0 or not 0.0 <= args.friction <= 2.0 or args.wind_mps < 0:
        ap.error("--elevation-deg must be in (-90, 90], --friction 0..2, --wind-mps >= 0")
    try:
        motor = load_eng(args.motor)
    except MotorError as exc:
        print(f"rocket_flight: {exc}", file=sys.stderr)
        return 2
    body = RocketBody(args.dry_mass_kg, args.diameter_m, args.cd, motor, args.cd_mach)
    try:
        r = fly_from_ground(body, args.rail_length_m, args.elevation_deg, args.heading_deg, args.friction,
                            wind_ned_mps=wind_vector_ned(args.wind_mps, args.wind_from_deg), dt_s=args.dt)
    except ValueError as exc:
        print(f"rocket_flight: {exc}", file=sys.stderr)
        return 2
    out = {"apogee_m": r.apogee_m, "apogee_time_s": r.apogee_time_s, "max_speed_mps": r.max_speed_mps,
           "max_mach": r.max_mach, "rail_exit_speed_mps": r.rail_exit_speed_mps,
           "burnout_time_s": r.burnout_time_s, "burnout_speed_mps": r.burnout_speed_mps,
           "flight_time_s": r.flight_time_s, "impact_range_m": r.impact_range_m}
    print(f"{motor.designation} ({motor.maker}, {motor.total_impulse_ns:.0f} N·s, {motor.burn_time_s:g} s) in a "
          f"{args.dry_mass_kg:g} kg rocket ({body.mass(0):.3f} kg at lift-off), {args.elevation_deg:g}° rail "
          f"of {args.rail_length_m:g} m")
    print(f"  rail exit {r.rail_exit_speed_mps:.1f} m/s at {r.rail_exit_time_s:.3f} s; "
          f"burnout {r.burnout_time_s:.2f} s "
          f"at {r.burnout_speed_mps:.1f} m/s; apogee {r.apogee_m:.1f} m at {r.apogee_time_s:.2f} s; "
          f"max {r.max_speed_mps:.1f} m/s (Mach {r.max_mach:.2f}); lands {r.impact_range_m:.1f} m away "
          f"after {r.flight_time_s:.2f} s")
    if args.plot is not None:
        try:
            import matplotlib
        except ImportError:
            print("--plot needs matplotlib: pip install -e '.[plot]'", file=sys.stderr)
            return 2
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        args.plot.mkdir(parents=True, exist_ok=True)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), dpi=90)
        rng = [math.hypot(p[1], p[2]) for p in r.trajectory]
        a1.plot(rng, [p[3] for p in r.trajectory])
        a1.set_xlabel("range (m)")
        a1.set_ylabel("height (m)")
        a1.set_title(f"{motor.designation}: trajectory")
        a2.plot(motor.times_s, motor.thrust_n, "o-", ms=3)
        a2.set_xlabel("time (s)")
        a2.set_ylabel("thrust (N)")
        a2.set_title(f"{motor.designation}: thrust curve ({motor.total_impulse_ns:.0f} N·s)")
        for a in (a1, a2):
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        path = args.plot / f"rocket_{motor.designation}.png"
        fig.savefig(path)
        print(f"wrote {path}")
    if args.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
