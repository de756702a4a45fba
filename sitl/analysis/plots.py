"""Figures (matplotlib, the ``plot`` extra): the study's Figs. 3-6 / 11-14 and flight plots.

Imported only when a tool is asked to plot; the package never needs it otherwise.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")  # files, never a window
import matplotlib.pyplot as plt  # noqa: E402


def bisection_figures(result: Any, function: str, out_dir: Path) -> list[Path]:
    """Root approximation, interval width, convergence ratio and error per iteration (4 PNGs)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    its = result.iterations
    n = [it.iteration for it in its]
    series = [
        ("root_approximation", "midpoint c (m/s)", [it.midpoint for it in its], False,
         "Root approximation vs. iteration"),
        ("interval_contraction", "bracket width (m/s)", [it.width for it in its], True, "Interval contraction"),
        ("convergence_rate", "|c_n - c_n-1| / |c_n-1 - c_n-2|", [it.convergence_ratio for it in its], False,
         "Convergence rate vs. iteration"),
        ("error_reduction", "error estimate, half width (m/s)", [it.error_estimate for it in its], True,
         "Error reduction vs. iteration"),
    ]
    paths = []
    for name, ylabel, ys, log, title in series:
        fig, ax = plt.subplots(figsize=(6, 4), dpi=80)
        pts = [(x, y) for x, y in zip(n, ys) if y is not None]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3)
        if log:
            ax.set_yscale("log")
        ax.set_xlabel("iteration")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title} ({function}, rule {result.rule})")
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        path = out_dir / f"{function}_{name}.png"
        fig.savefig(path)
        plt.close(fig)
        paths.append(path)
    return paths


def flight_figures(log: Any, out_dir: Path, stem: str = "flight") -> list[Path]:
    """Position, velocity, attitude and energy over time, and the ground track with the rocket."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []

    def save(fig, name):
        fig.tight_layout()
        p = out_dir / f"{stem}_{name}.png"
        fig.savefig(p)
        plt.close(fig)
        paths.append(p)

    t, lp = log.series("LOCAL_POSITION_NED", ("x", "y", "z", "vx", "vy", "vz"))
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), dpi=80, sharex=True)
    for k, lab in zip(("x", "y"), ("north", "east")):
        axes[0].plot(t, lp[k], label=lab)
    axes[0].plot(t, [-z for z in lp["z"]], label="altitude")
    axes[0].set_ylabel("m")
    axes[0].legend()
    axes[0].set_title("Position (cf. the study's Fig. 8)")
    for k, lab in zip(("vx", "vy", "vz"), ("v north", "v east", "v down")):
        axes[1].plot(t, lp[k], label=lab)
    axes[1].set_ylabel("m/s")
    axes[1].set_xlabel("time (s)")
    axes[1].legend()
    axes[1].set_title("Velocity (cf. Fig. 9)")
    save(fig, "position_velocity")

    t, att = log.series("ATTITUDE", ("roll", "pitch", "yaw"))
    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=80)
    for k in ("roll", "pitch", "yaw"):
        ax.plot(t, [v * 57.29578 for v in att[k]], label=k)
    ax.set_ylabel("deg")
    ax.set_xlabel("time (s)")
    ax.legend()
    ax.set_title("Attitude")
    save(fig, "attitude")

    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=80)
    for name in ("E_KIN", "E_POT", "E_ROT", "E_TOT"):
        te, ve = log.named(name)
        ax.plot(te, ve, label=name)
    ax.set_ylabel("J")
    ax.set_xlabel("time (s)")
    ax.legend()
    ax.set_title("Energy (cf. Fig. 10; E_SPEC = E_TOT/m is Table 7's quantity)")
    save(fig, "energy")

    t, acc = log.series("HIGHRES_IMU", ("xacc", "yacc", "zacc"))
    if t:
        fig, ax = plt.subplots(figsize=(7, 3.5), dpi=80)
        for k in ("xacc", "yacc", "zacc"):
            ax.plot(t, acc[k], label=k)
        ax.set_ylabel("m/s^2 (specific force, body)")
        ax.set_xlabel("time (s)")
        ax.legend()
        ax.set_title("Accelerometer (cf. Fig. 16)")
        save(fig, "acceleration")

    fig, (ax, side) = plt.subplots(1, 2, figsize=(11, 5), dpi=80)
    ax.plot(lp["y"], lp["x"], label="quadcopter")
    side.plot(lp["x"], [-z for z in lp["z"]], label="quadcopter")
    rt, rp = log.rocket_track()
    if rt:
        ax.plot([p[1] for p in rp], [p[0] for p in rp], "--", label="rocket")
        ax.plot([rp[-1][1]], [rp[-1][0]], "x", color="red", label="rocket impact")
        side.plot([p[0] for p in rp], [-p[2] for p in rp], "--", label="rocket")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend()
    ax.set_title("Ground track")
    side.set_xlabel("north (m)")
    side.set_ylabel("height above home (m)")
    side.legend()
    side.set_title("Side view: the rocket's trajectory")
    save(fig, "ground_track")
    return paths
