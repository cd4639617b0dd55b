"""Errors raised by :mod:`taems`.

The tree::

    TaemsError                  every error this package raises
    ├── DistributionError       a distribution's pairs are not a probability distribution
    ├── ParseError              a TTAEMS/TOML/JSON text is malformed (file, line, column, spec)
    ├── StructureError          a parsed structure is inconsistent (unknown child, cycle, ...)
    └── EvaluationError         a schedule names a method the structure does not have

``ParseError`` and ``StructureError`` carry the location of the problem so a tool
can print ``file:line:column: message`` and a running platform can log it and go on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import final

__all__ = [
    "DistributionError",
    "EvaluationError",
    "Location",
    "ParseError",
    "StructureError",
    "StructureIssue",
    "TaemsError",
]


class TaemsError(Exception):
    """Base class of every error raised by :mod:`taems`."""


@final
class DistributionError(TaemsError, ValueError):
    """The value/probability pairs given are not a probability distribution."""


@final
@dataclass(frozen=True, slots=True)
class Location:
    """Where in a source text something was written.

    Attributes:
        file: The file name (``"<string>"`` for text given directly).
        line: 1-based line number.
        column: 1-based column number.
    """

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


@final
class ParseError(TaemsError, ValueError):
    """A TAEMS text could not be read.

    Attributes:
        location: Where the problem is.
        spec: The spec being read (``spec_method``), or ``""`` at file level.
        expected: What the parser expected to find there.
        found: What it found instead.
    """

    def __init__(self, location: Location, spec: str, expected: str, found: str) -> None:
        self.location = location
        self.spec = spec
        self.expected = expected
        self.found = found
        where = f" in {spec}" if spec else ""
        super().__init__(f"{location}:{where} expected {expected}, found {found}")


@final
@dataclass(frozen=True, slots=True)
class StructureIssue:
    """One inconsistency found by :func:`taems.validate`.

    Attributes:
        label: The label of the spec at fault.
        message: What is wrong, naming the field.
        location: Where the spec was written, when the structure came from a file.
    """

    label: str
    message: str
    location: Location | None = None

    def __str__(self) -> str:
        prefix = f"{self.location}: " if self.location is not None else ""
        return f"{prefix}{self.label}: {self.message}"


@final
class StructureError(TaemsError, ValueError):
    """A structure is inconsistent; ``issues`` lists every problem found, in file order."""

    def __init__(self, issues: tuple[StructureIssue, ...]) -> None:
        self.issues = issues
        super().__init__("\n".join(str(issue) for issue in issues))


@final
class EvaluationError(TaemsError, ValueError):
    """A schedule or runtime state does not fit the structure it is evaluated against."""
