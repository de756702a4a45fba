#!/usr/bin/env python3
"""Print A and B of the linear model about hover (the study's Eq. 34-35).

The matrices are Jacobians of the simulator's nonlinear model at level hover,
in our NED/FRD convention (default) or the study's z-up frame (``--frame
study``), beside the study's printed Eq. 35 and the cells where they differ.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from sitl.config import load_vehicle
from sitl.errors import ConfigError
from sitl.physics.linear import (
    INPUT_NAMES,
    STATE_NAMES,
    hover_linearization,
    study_printed_model,
    to_study_frame,
)
from sitl.physics.model import QuadModel


def _print_matrix(title: str, m: np.ndarray, rows: tuple[str, ...], cols: tuple[str, ...]) -> None:
    print(title)
    print(" " * 10 + "".join(f"{c:>10}" for c in cols))
    for name, row in zip(rows, m):
        print(f"{name + '_dot':>10}" + "".join(f"{v:10.4g}" if v else f"{'0':>10}" for v in row))
    print()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--vehicle", default="default", help="vehicle name or YAML file (default: default)")
    ap.add_argument("--frame", choices=("ned", "study"), default="ned",
                    help="NED/FRD (ours) or the study's z-up frame")
    ap.add_argument("--empty", action="store_true", help="without the rocket (4 kg)")
    args = ap.parse_args(argv)
    try:
        vehicle = load_vehicle(args.vehicle).vehicle
    except ConfigError as exc:
        print(exc, file=sys.stderr)
        return 2
    body = QuadModel.create(vehicle, not args.empty).body
    lin = hover_linearization(body)
    if args.frame == "study":
        lin = to_study_frame(lin)
    mass = body.mass_kg
    print(f"hover linearisation, m = {mass:g} kg, frame {args.frame}, state of Eq. 34\n")
    _print_matrix("A", lin.A, STATE_NAMES, STATE_NAMES)
    _print_matrix("B", lin.B, STATE_NAMES, INPUT_NAMES)
    inertia = body.inertia_kgm2
    diag = (inertia[0][0], inertia[1][1], inertia[2][2])
    printed = study_printed_model(mass, diag, body.gravity_mps2)
    for name, ours, theirs in (("A", lin.A, printed.A), ("B", lin.B, printed.B)):
        cols = STATE_NAMES if name == "A" else INPUT_NAMES
        cells = [(i, j) for i, j in zip(*np.nonzero(np.abs(ours - theirs) > 1e-9))]
        if not cells:
            print(f"{name}: equal to the study's printed Eq. 35")
        for i, j in cells:
            print(f"{name}[{STATE_NAMES[i]}_dot, {cols[j]}]: ours {ours[i, j]:.6g}, "
                  f"printed {theirs[i, j]:.6g}")
    print("\n(the printed A has 11 columns; it is completed here by the meaning of its rows)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
