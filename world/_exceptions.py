"""Errors raised by the world package.

The tree::

    WorldError
    ├── ScenarioError      a scenario TOML file is malformed (names file, key, reason)
    ├── ActionError        an action cannot be decoded or refers to nothing known
    └── RecordingError     a recorded run cannot be read back (names file, line, reason)

A running world process never lets these escape for input that came from an agent:
it logs them and keeps stepping. They escape only at start-up (a bad scenario) or
from offline tools (replay, render).
"""

from __future__ import annotations

__all__ = ["ActionError", "RecordingError", "ScenarioError", "WorldError"]


class WorldError(Exception):
    """Base class of every error the world package raises on purpose."""


class ScenarioError(WorldError):
    """A scenario file is malformed.

    Attributes:
        path: The file that was read (``"<string>"`` when parsed from text).
        key: The dotted key path of the bad value, e.g. ``agents[1].radius``.
        reason: What was expected.
    """

    def __init__(self, path: str, key: str, reason: str) -> None:
        self.path = path
        self.key = key
        self.reason = reason
        super().__init__(f"{path}: {key}: {reason}")


class ActionError(WorldError):
    """An agent's action is malformed or refers to an unknown action or object."""


class RecordingError(WorldError):
    """A recording file is malformed.

    Attributes:
        path: The recording file.
        line: The 1-based line number of the bad record (0 for the file as a whole).
        reason: What was expected.
    """

    def __init__(self, path: str, line: int, reason: str) -> None:
        self.path = path
        self.line = line
        self.reason = reason
        super().__init__(f"{path}:{line}: {reason}")
