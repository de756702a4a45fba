"""Where the checkout's files are, for tests that read them (imported as helpers.paths, never through a
conftest: two conftest modules would shadow each other's names)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "mission_files"
