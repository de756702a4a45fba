"""Exceptions the package raises for a user's mistake (never for a peer's bad packet)."""

from __future__ import annotations


class SitlError(Exception):
    """Base class of this package's errors."""


class ConfigError(SitlError, ValueError):
    """A vehicle file is wrong.  The message names the file and each bad key path."""

    def __init__(self, source: str, problems: list[str]) -> None:
        self.source = source
        self.problems = list(problems)
        lines = "\n".join(f"  {source}: {p}" for p in self.problems)
        super().__init__(f"invalid vehicle configuration ({len(self.problems)} problem(s)):\n{lines}")


class ParamError(SitlError, KeyError):
    """An autopilot parameter name is unknown or a value is out of its range."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""
