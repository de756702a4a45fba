"""The benchmark's figures where people read them: one saved run (``docs/bench.json``, written by
``tools/bench.py --save``) rendered into the README's headline table and the performance page, so
no figure is copied by hand into two places (``tools/bench.py --update-docs`` rewrites both blocks;
a unit test fails when they differ from the saved run).

A block is the text between ``<!-- bench:NAME -->`` and ``<!-- /bench:NAME -->``.
"""

from __future__ import annotations

import re
from typing import Any, Callable

Row = tuple[str, Callable[[dict[str, Any]], str]]


def _x(key: str) -> Callable[[dict[str, Any]], str]:
    return lambda d: f"{d[key]:g}×"


#: the README's headline rows: what, and how to write it from a run
HEADLINE: tuple[Row, ...] = (
    ("physics alone, 1 kHz (`physics_rtf`)", _x("physics_rtf")),
    ("physics + sensors + estimator + autopilot, socket-free (`loop_rtf`)", _x("loop_rtf")),
    ("the whole simulator with MAVLink telemetry (`sitl_rtf`)",
     lambda d: f"{d['sitl_rtf']:g}×, {d['sitl_vs_arducopter']:g}× ArduCopter SITL on its own model"
     if "sitl_vs_arducopter" in d else f"{d['sitl_rtf']:g}×"),
    ("one vehicle at real time (`realtime_cpu_pct`, `vehicles_per_core`)",
     lambda d: f"{d['realtime_cpu_pct']:g} % of a core; {d['vehicles_per_core']} vehicles in one process at 1.0×"),
    ("COMMAND_ACK round trip (`command_ack_p99_ms`)",
     lambda d: f"p50 {d['command_ack_p50_ms']:g} ms, p99 {d['command_ack_p99_ms']:g} ms"),
    ("dispersion launches per second, one Dask worker (`launches_per_s`)",
     lambda d: f"{d['launches_per_s']:g} (scaling {d['dispersion_scaling']:g} on two)"),
    ("Gymnasium agent steps per second, 100 Hz, one core (`gym_steps_per_s`)",
     lambda d: f"{d['gym_steps_per_s']:,}; {d['gym_resets_per_s']:,} resets/s"),
    ("ArduCopter on this physics over JSON, lockstep (`ardupilot_json_rtf`)",
     lambda d: f"{d['ardupilot_json_rtf']:g}× ({d['ardupilot_json_vs_builtin']:g} of its own model's "
               f"{d['ardupilot_builtin_rtf']:g}×)"),
)


def headline(d: dict[str, Any]) -> str:
    """The README's table of the run ``d`` (rows whose figures the run lacks are left out)."""
    lines = [f"The last full run of `python tools/bench.py`, {d.get('date', '?')}, on this project's "
             f"{d.get('machine', '?')} machine (Python {d.get('python', '?')}), saved in `docs/bench.json`:", "",
             "| quantity | measured |", "|---|---|"]
    for label, fmt in HEADLINE:
        try:
            lines.append(f"| {label} | {fmt(d)} |")
        except KeyError:
            continue
    return "\n".join(lines)


def every_figure(d: dict[str, Any]) -> str:
    """The performance page's table: every figure of the run, by its bench key."""
    lines = [f"Every figure of the last full run ({d.get('date', '?')}; `docs/bench.json`):", "",
             "| figure | value |", "|---|---|"]
    for k in sorted(d):
        if k not in ("date", "commit_note", "python", "machine"):
            lines.append(f"| `{k}` | {d[k]} |")
    return "\n".join(lines)


BLOCKS: dict[str, Callable[[dict[str, Any]], str]] = {"headline": headline, "figures": every_figure}


def _replacer(body: str) -> Callable[[re.Match[str]], str]:
    """A block's markers kept, its contents replaced by ``body``."""
    return lambda m: m.group(1) + body + "\n" + m.group(2)


def update(text: str, d: dict[str, Any]) -> str:
    """``text`` with each bench block it holds rewritten from the run ``d``."""
    for name, render in BLOCKS.items():
        pattern = re.compile(rf"(<!-- bench:{name} -->\n)(?:.*?\n)?(<!-- /bench:{name} -->)", re.S)
        text = pattern.sub(_replacer(render(d)), text)
    return text
