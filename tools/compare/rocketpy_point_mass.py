#!/usr/bin/env python3
"""The same rocket in RocketPy (its 3-DOF point-mass model), for the comparison table of docs/motor.md.

Run it in an environment with RocketPy installed (it is not a dependency of this project):

  python -m venv /tmp/rpy && /tmp/rpy/bin/pip install rocketpy
  /tmp/rpy/bin/python tools/compare/rocketpy_point_mass.py --motor sitl/config/motors/Cesaroni_J360.eng \\
      --dry-mass-kg 1.5 --diameter-m 0.054 --cd 0.5 --rail-length-m 1.5 --elevation-deg 85

It prints the same JSON keys as tools/rocket_flight.py.  The environment is RocketPy's standard
atmosphere, no wind, at sea level; the motor's propellant and dry masses are the .eng file's.
"""

from __future__ import annotations

import argparse
import json


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--motor", required=True)
    ap.add_argument("--dry-mass-kg", type=float, required=True)
    ap.add_argument("--diameter-m", type=float, required=True)
    ap.add_argument("--cd", type=float, required=True)
    ap.add_argument("--rail-length-m", type=float, required=True)
    ap.add_argument("--elevation-deg", type=float, required=True)
    ap.add_argument("--heading-deg", type=float, default=0.0)
    ap.add_argument("--weathercock", type=float, default=100.0,
                    help="RocketPy's weathercock_coeff (1/s): how fast the nose turns into the relative wind; "
                         "ours turns at once (default 100)")
    args = ap.parse_args()
    from rocketpy import Environment, Flight, PointMassMotor, PointMassRocket

    header = next(line.split() for line in open(args.motor) if line.strip() and not line.startswith(";"))
    propellant, total = float(header[4]), float(header[5])
    env = Environment(latitude=0, longitude=0, elevation=0)
    env.set_atmospheric_model(type="standard_atmosphere")
    motor = PointMassMotor(thrust_source=args.motor, dry_mass=total - propellant, propellant_initial_mass=propellant)
    rocket = PointMassRocket(radius=args.diameter_m / 2, mass=args.dry_mass_kg, center_of_mass_without_motor=0,
                             power_off_drag=args.cd, power_on_drag=args.cd, weathercock_coeff=args.weathercock)
    rocket.add_motor(motor, position=0)
    f = Flight(rocket=rocket, environment=env, rail_length=args.rail_length_m, inclination=args.elevation_deg,
               heading=args.heading_deg, simulation_mode="3 DOF", terminate_on_apogee=False)
    out = {"apogee_m": float(f.apogee - env.elevation), "apogee_time_s": float(f.apogee_time),
           "max_speed_mps": float(f.max_speed), "max_mach": float(f.max_mach_number),
           "rail_exit_speed_mps": float(f.out_of_rail_velocity), "burnout_time_s": float(motor.burn_out_time),
           "flight_time_s": float(f.t_final), "impact_range_m": float((f.x_impact ** 2 + f.y_impact ** 2) ** 0.5)}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
