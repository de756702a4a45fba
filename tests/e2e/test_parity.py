"""Parity with the real ArduCopter, measured in CI: the same conversation with ArduCopter SITL
(``--model quad``) and with ours, compared answer by answer (``sitl.parity``; ``tools/parity.py``).

Fails on any difference that ``sitl/parity/kept.py`` does not explain, and prints the report.
"""

from __future__ import annotations

import pytest

from helpers.arducopter import arducopter_or_skip
from sitl.parity.compare import IDENTICAL, summary
from sitl.parity.report import markdown
from sitl.parity.run import run, save

pytestmark = pytest.mark.e2e


def test_every_difference_from_arducopter_is_explained(tmp_path):
    binary, copter_parm = arducopter_or_skip()
    result = run(binary, copter_parm, speedup=10.0)
    md, _js = save(result, tmp_path)
    print("\n" + markdown(result.findings, result.meta).split("\n## ")[0])
    s = summary(result.findings)
    # Every category was asked and answered by both (a probe that got nothing would show as empty).
    for cat in ("identity", "streams", "params", "commands", "refusals", "missions", "ftp", "qgc"):
        assert s[cat][IDENTICAL] > 0, (cat, s.get(cat))
    # The three states were reached on both vehicles (armed on the ground, flying GUIDED at 20 m).
    keys = {f.key for f in result.findings if f.category == "commands"}
    assert any(k.startswith("flying GUIDED at 20 m: ") for k in keys)
    assert not any("never" in str(f.ours) + str(f.reference) for f in result.findings if f.category == "commands")
    # ArduCopter's parameter count, and ours matched by name, type and default.
    assert result.meta["handler_errors"] == 0  # every probe, the bad ones too, answered without a handler raising
    assert result.meta["params"]["reference"] > 1000 and result.meta["params"]["matched"] >= 120
    unexplained = [f"{f.category}: {f.key}: {f.how or (f.ours, f.reference)}" for f in result.unexplained]
    assert not unexplained, f"differences from ArduCopter not in sitl/parity/kept.py (report {md}):\n" + \
        "\n".join(unexplained)
