"""Agent identifiers."""

from __future__ import annotations

from dataclasses import dataclass
from typing import final

__all__ = ["AID"]

_FORBIDDEN = frozenset('@ \t\r\n()"')


@final
@dataclass(frozen=True, slots=True)
class AID:
    """The identity of one agent: a local ``name`` on a ``platform``.

    ``str(aid)`` is ``name@platform`` (just ``name`` when the platform is not
    known yet; :meth:`agentrt.Agent.send` qualifies such names with the sending
    agent's platform). Two AIDs are equal when name and platform are equal, so
    AIDs work as dictionary keys.

    Invariant: ``name`` is non-empty and holds no ``@``, whitespace, parenthesis
    or double quote, so ``str(aid)`` parses back unambiguously (:meth:`parse`).
    The same holds for ``platform`` when given.

    >>> str(AID("buyer", "demo"))
    'buyer@demo'
    >>> AID.parse("buyer@demo") == AID("buyer", "demo")
    True
    """

    name: str
    platform: str | None = None

    def __post_init__(self) -> None:
        _check_part("name", self.name)
        if self.platform is not None:
            _check_part("platform", self.platform)

    def __str__(self) -> str:
        return self.name if self.platform is None else f"{self.name}@{self.platform}"

    @classmethod
    def parse(cls, text: str) -> AID:
        """Build an AID from ``name`` or ``name@platform``.

        Raises:
            ValueError: when a part is empty or holds a forbidden character.
        """
        name, sep, platform = text.partition("@")
        return cls(name, platform if sep else None)

    def with_platform(self, platform: str) -> AID:
        """Return this AID on ``platform`` (itself when it already names one)."""
        return self if self.platform is not None else AID(self.name, platform)


def _check_part(field: str, value: str) -> None:
    if not isinstance(value, str) or not value:
        raise ValueError(f"AID {field}: expected a non-empty string, got {value!r}")
    if not _FORBIDDEN.isdisjoint(value):
        raise ValueError(
            f"AID {field}: expected no '@', whitespace, parentheses or quotes, got {value!r}"
        )
