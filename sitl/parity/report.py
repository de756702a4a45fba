"""The parity report: a table per category (identical / different / only one has it), as Markdown and JSON."""

from __future__ import annotations

import json
from typing import Any

from sitl.parity.compare import DIFFERENT, IDENTICAL, ONLY_OURS, ONLY_REFERENCE, Finding, summary
from sitl.parity.kept import CLIENT_READS

LABEL = {DIFFERENT: "different", ONLY_OURS: "only ours", ONLY_REFERENCE: "only ArduCopter"}


def _cell(v: Any) -> str:
    text = json.dumps(v) if not isinstance(v, str) else v
    text = text.replace("|", "\\|").replace("\n", " ")
    return text if len(text) <= 90 else text[:87] + "..."


def markdown(findings: list[Finding], meta: dict[str, Any]) -> str:
    """The whole report."""
    s = summary(findings)
    lines = ["# Parity with ArduCopter", "",
             f"ArduCopter: {meta.get('reference', '?')}; ours: {meta.get('ours', '?')}. "
             "Every answer of ours held against ArduCopter's to the same message in the same state "
             "(`tools/parity.py`).", "",
             "| category | identical | different | only ours | only ArduCopter | kept | unexplained |",
             "|---|---|---|---|---|---|---|"]
    for cat, c in s.items():
        lines.append(f"| {cat} | {c[IDENTICAL]} | {c[DIFFERENT]} | {c[ONLY_OURS]} | {c[ONLY_REFERENCE]} | "
                     f"{c['kept']} | {c['unexplained']} |")
    pm = meta.get("params", {})
    if pm:
        lines += ["", f"Parameters: ours {pm.get('ours')}, ArduCopter {pm.get('reference')}; "
                      f"{pm.get('matched')} of ours match ArduCopter's name, type and default."]
    missing = sorted(f.key for f in findings if f.category == "params" and f.verdict == ONLY_REFERENCE
                     and f.key in CLIENT_READS)
    if missing:
        lines += ["", "ArduCopter parameters that clients read and we lack: "
                  + ", ".join(f"`{k}` ({', '.join(CLIENT_READS[k])})" for k in missing) + "."]
    for cat in s:
        rows = [f for f in findings if f.category == cat and f.verdict != IDENTICAL
                and not (cat == "params" and f.verdict == ONLY_REFERENCE and f.reason is not None
                         and f.key not in CLIENT_READS)]
        if not rows:
            continue
        lines += ["", f"## {cat}", "", "| key | verdict | ours | ArduCopter | kept because |", "|---|---|---|---|---|"]
        for f in rows:
            reason = f.reason if f.reason is not None else "**unexplained**"
            lines.append(f"| {_cell(f.key)} | {LABEL[f.verdict]} | {_cell(f.how or f.ours)} | "
                         f"{_cell(f.reference) if not f.how else ''} | {_cell(reason)} |")
    return "\n".join(lines) + "\n"


def as_json(findings: list[Finding], meta: dict[str, Any]) -> dict[str, Any]:
    return {"meta": meta, "summary": summary(findings), "findings": [f.as_dict() for f in findings]}
