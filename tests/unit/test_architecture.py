"""The layering, checked: pure layers import no I/O, and only sitl/mavlink imports pymavlink."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[2] / "sitl"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def _files(sub: str) -> list[Path]:
    return sorted((PKG / sub).rglob("*.py"))


@pytest.mark.parametrize("layer,forbidden", [
    ("physics", ("time", "socket", "logging", "random", "yaml", "pymavlink", "select", "sitl.config",
                 "sitl.runtime", "sitl.mavlink", "sitl.autopilot")),
    ("autopilot", ("time", "socket", "select", "yaml", "pymavlink", "sitl.config", "sitl.runtime",
                   "sitl.mavlink")),
    ("core", ("time", "socket", "logging", "random", "yaml", "pymavlink", "numpy")),
])
def test_pure_layers_import_no_io(layer, forbidden):
    for f in _files(layer):
        bad = {m for m in _imports(f) if any(m == x or m.startswith(x + ".") for x in forbidden)}
        assert not bad, f"{f.relative_to(PKG)} imports {sorted(bad)}"


def test_only_the_mavlink_package_imports_pymavlink():
    for f in PKG.rglob("*.py"):
        if "mavlink" in f.relative_to(PKG).parts:
            continue
        assert not any(m.startswith("pymavlink") for m in _imports(f)), f.relative_to(PKG)


def test_wall_clock_is_read_in_one_module():
    readers = [f.relative_to(PKG) for f in PKG.rglob("*.py")
               if "time" in _imports(f) and "time." in f.read_text(encoding="utf-8")]
    # runtime/clock.py is the simulator's clock; the client used by tools and tests (mavlink/client.py),
    # the run-time helpers behind tools (analysis/) and the logger measure wall time for people.
    allowed = {Path("runtime/clock.py"), Path("mavlink/client.py"), Path("analysis/link_study.py"),
               Path("analysis/mission_runner.py"), Path("analysis/telemetry_logger.py"),
               Path("analysis/sweep.py"), Path("analysis/soak.py")}
    assert set(readers) <= allowed, sorted(set(readers) - allowed)
