"""The benchmark's figures are written in one place (docs/bench.json) and rendered into the pages."""

from __future__ import annotations

import json
from pathlib import Path

from sitl.analysis.bench_figures import BLOCKS, update

ROOT = Path(__file__).resolve().parents[2]
SAVED = json.loads((ROOT / "docs" / "bench.json").read_text(encoding="utf-8"))


def test_the_pages_show_the_saved_run():
    # `python tools/bench.py --save docs/bench.json --update-docs` after a full run keeps these equal.
    for page in (ROOT / "README.md", ROOT / "docs" / "performance.md"):
        text = page.read_text(encoding="utf-8")
        assert update(text, SAVED) == text, f"{page.name}: run tools/bench.py --update-docs"


def test_each_block_is_in_a_page_and_renders_the_run():
    pages = (ROOT / "README.md").read_text(encoding="utf-8") + (ROOT / "docs" / "performance.md").read_text(
        encoding="utf-8")
    for name in BLOCKS:
        assert f"<!-- bench:{name} -->" in pages and f"<!-- /bench:{name} -->" in pages
    changed = update("<!-- bench:headline -->\nold\n<!-- /bench:headline -->", dict(SAVED, loop_rtf=123.0))
    assert "123×" in changed and "old" not in changed
