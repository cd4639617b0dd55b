"""Errors raised by the ACL layer.

The tree::

    ValueError
    └── ACLDecodeError     bytes that are not a valid message in the given format
"""

from __future__ import annotations

from typing import final

__all__ = ["ACLDecodeError"]


@final
class ACLDecodeError(ValueError):
    """Bytes from the wire are not a valid ACL message.

    A receiver never crashes on bad input: :func:`agentrt.acl.loads` raises this,
    and a running platform logs it and keeps going.

    Attributes:
        format: the codec that failed (``"json"`` or ``"fipa"``).
        field: the message parameter (or syntactic element) that was wrong.
        expected: what the codec wanted there.
        got: a short rendering of what it found.
        position: the byte offset of the problem (``fipa`` only), else ``None``.
    """

    def __init__(
        self, format: str, field: str, expected: str, got: str, position: int | None = None
    ) -> None:
        self.format = format
        self.field = field
        self.expected = expected
        self.got = got
        self.position = position
        where = "" if position is None else f" at byte {position}"
        super().__init__(f"{format}: {field}{where}: expected {expected}, got {got}")
