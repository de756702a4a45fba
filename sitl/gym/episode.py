"""What an episode is drawn from: a dispersion study's description, plus when the launch happens.

An environment's uncertainty and a study's are one description: the study file's ``launch``
(velocity, recoil model and fraction, pulse, thesis window), ``environment`` (wind, turbulence,
sensor noise), ``params`` (any parameter, e.g. ``SIM_SHOVE_*``) and ``vehicle`` (which carries the
rocket's motor, e.g. ``j360``), in the same YAML form (:mod:`sitl.study.spec`), as a path, a mapping
or a parsed :class:`~sitl.study.spec.Study`.  The study's ``runs`` and ``batch`` mean nothing here;
a ``sweep`` chooses a point with ``point``.  ``launch_time_s`` (a quantity in the same form) says when,
after the episode starts in the 50 m hover, the rocket is fired.

Each episode's draws come from its own generator, seeded from the environment's (Gymnasium's
``np_random``), and so does the simulation's: an episode is a function of that seed alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from sitl.config.loader import resolve_vehicle_path
from sitl.study.spec import Quantity, Study, StudyError, load_study, parse_quantity, parse_study

#: The distribution an environment draws from unless told otherwise: the shipped momentum study's
#: (tools/studies/momentum_wind.yaml) without its sweep: about 60 m/s in an uncertain wind.
DEFAULT_STUDY: dict[str, Any] = {
    "name": "gym-default",
    "vehicle": "default",
    "launch": {"velocity_mps": {"normal": [60.0, 1.5]}, "model": "momentum",
               "recoil_fraction": {"uniform": [0.03, 0.08]}},
    "environment": {"wind_speed_mps": {"uniform": [0.0, 8.0]}, "wind_from_deg": {"uniform": [0.0, 360.0]},
                    "turbulence_mps": 1.0},
    "params": {"SIM_GYR1_RND": 0.5, "SIM_ACC1_RND": 0.2},
}
#: When the rocket is fired, seconds after the episode starts (uniform between).
DEFAULT_LAUNCH_TIME_S: dict[str, Any] = {"uniform": [1.0, 3.0]}


@dataclass(frozen=True)
class Episode:
    """One episode's draws: its seed, the study inputs (dotted keys) and the launch time (s; None: no launch)."""

    seed: int
    inputs: dict[str, Any]
    launch_time_s: float | None


class EpisodeSource:
    """Draws episodes from a study and a launch-time quantity (checked once, at construction)."""

    def __init__(self, study: str | Path | Mapping[str, Any] | Study | None = None, point: int = 0,
                 launch_time_s: Any = None, launch: bool = True) -> None:
        if study is None:
            study = DEFAULT_STUDY
        if isinstance(study, Study):
            self.study = study
        elif isinstance(study, Mapping):
            self.study = parse_study(dict(study), "<study mapping>")
        else:
            self.study = load_study(study)
        n_points = len(self.study.points())
        if not isinstance(point, int) or not 0 <= point < n_points:
            raise StudyError(self.study.source or "<study>", [f"point: expected 0..{n_points - 1}, got {point!r}"])
        self.point = point
        self.launch = bool(launch)
        problems: list[str] = []
        q = parse_quantity(DEFAULT_LAUNCH_TIME_S if launch_time_s is None else launch_time_s,
                           "launch_time_s", problems)
        if q is not None and not _within(q, 0.0, 600.0):
            problems.append(f"launch_time_s: must lie within 0..600 s, got {q.kind} {list(q.args)}")
        if problems or q is None:
            raise StudyError("<environment>", problems)
        self.launch_time: Quantity = q

    def vehicle_path(self) -> Path:
        """The study's vehicle file (a shipped name, or a path relative to the study file)."""
        src = Path(self.study.source) if self.study.source and not self.study.source.startswith("<") else None
        return resolve_vehicle_path(self.study.vehicle, src.resolve().parent if src is not None else None)

    def draw(self, seed: int) -> Episode:
        """The episode of ``seed``: the study's inputs, then the launch time, from one generator."""
        rng = np.random.default_rng(seed)
        inputs = self.study.sample(rng, self.point)
        t = float(self.launch_time.sample(rng))
        if not self.launch:
            inputs = {k: v for k, v in inputs.items() if not k.startswith("launch.")}
        return Episode(seed, inputs, min(max(t, 0.0), 600.0) if self.launch else None)


def _within(q: Quantity, lo: float, hi: float) -> bool:
    """Whether a quantity's values can only fall within [lo, hi] (normal: its mean must)."""
    if q.kind == "const" or q.kind == "choice":
        return all(isinstance(a, float) and lo <= a <= hi for a in q.args)
    if q.kind == "uniform":
        return lo <= q.args[0] and q.args[1] <= hi
    if q.kind == "truncnormal":
        return lo <= q.args[2] and q.args[3] <= hi
    return lo <= q.args[0] <= hi  # normal: drawn values are clamped into the range
