"""One parity run: both vehicles through the conversation, then the comparison."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from sitl.parity.compare import IDENTICAL, Finding, compare
from sitl.parity.probes import Conversation, Observations, converse, probe_params
from sitl.parity.vehicles import start_ours, start_reference


@dataclass
class ParityRun:
    ours: Observations
    reference: Observations
    findings: list[Finding]
    meta: dict[str, Any]

    @property
    def unexplained(self) -> list[Finding]:
        return [f for f in self.findings if f.unexplained]


def run(binary: Path, copter_parm: Path | None, speedup: float = 10.0,
        say: Callable[[str], None] = lambda _s: None) -> ParityRun:
    """Start each vehicle in turn, converse, stop it; then compare."""
    observations: dict[str, Observations] = {}
    handler_errors: int | None = None
    for name, start in (("reference", lambda: start_reference(binary, copter_parm, speedup)),
                        ("ours", lambda: start_ours(speedup))):
        v = start()
        try:
            observations[name] = converse(v, say)
        finally:
            errors = v.stop()
            if name == "ours":
                handler_errors = errors
    ours, ref = observations["ours"], observations["reference"]
    # A parameter's default is the firmware's own, not copter.parm's (which sim_vehicle.py loads, so
    # the conversation runs with it): read once more from an ArduCopter started with no defaults file.
    say("ArduCopter without copter.parm: its parameters' defaults")
    bare = start_reference(binary, None, speedup)
    try:
        c = Conversation(bare)
        c.sim_wait(3.0)
        bare_obs: Observations = {}
        probe_params(c, bare_obs)
    finally:
        bare.stop()
    for name, p in ref.get("params", {}).items():
        b = bare_obs.get("params", {}).get(name)
        if b is not None:
            p["default"] = b["default"]
    findings = compare(ours, ref)
    matched = sum(1 for f in findings if f.category == "params" and f.verdict == IDENTICAL)
    av = ref.get("identity", {}).get("AUTOPILOT_VERSION.flight_sw_version", "?")
    meta = {"reference": f"ArduCopter {av} SITL ({binary.name}, --model quad, copter.parm)",
            "ours": "sitl --scenario ground (vehicle 'default')", "speedup": speedup,
            "handler_errors": handler_errors,
            "params": {"ours": ours.get("params_meta", {}).get("count"),
                       "reference": ref.get("params_meta", {}).get("count"), "matched": matched}}
    return ParityRun(ours, ref, findings, meta)


def save(result: ParityRun, out_dir: Path) -> tuple[Path, Path]:
    """``parity.md`` and ``parity.json`` (with both vehicles' raw observations) in ``out_dir``."""
    from sitl.parity.report import as_json, markdown
    out_dir.mkdir(parents=True, exist_ok=True)
    md, js = out_dir / "parity.md", out_dir / "parity.json"
    md.write_text(markdown(result.findings, result.meta))
    doc = as_json(result.findings, result.meta)
    doc["observations"] = {"ours": result.ours, "reference": result.reference}
    js.write_text(json.dumps(doc, indent=1, default=str))
    return md, js
