"""Message templates: composable predicates over ACL messages."""

from __future__ import annotations

from collections.abc import Callable
from enum import Enum
from typing import Final, final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative

__all__ = ["MessageTemplate"]

Predicate = Callable[[ACLMessage], bool]


class _Unset(Enum):
    UNSET = "unset"


_UNSET: Final = _Unset.UNSET


@final
class MessageTemplate:
    """A predicate on messages, built from field equalities and combined with ``& | ~``.

    ``MessageTemplate(performative=Performative.INFORM, conversation_id="c1")``
    matches messages whose fields equal every given value (fields not given
    are not checked; a field given as ``None`` requires it to be absent).
    ``receiver=aid`` matches when ``aid`` is among the receivers. Templates are
    immutable and pure: :meth:`match` depends only on the message.

    >>> from agentrt.acl import ACLMessage, Performative
    >>> m = ACLMessage(Performative.INFORM, conversation_id="c1")
    >>> t = MessageTemplate(performative=Performative.INFORM)
    >>> (t & MessageTemplate(conversation_id="c1")).match(m), (~t).match(m)
    (True, False)
    """

    __slots__ = ("_predicate", "_description")

    def __init__(
        self,
        *,
        performative: Performative | _Unset = _UNSET,
        sender: AID | None | _Unset = _UNSET,
        receiver: AID | _Unset = _UNSET,
        language: str | None | _Unset = _UNSET,
        encoding: str | None | _Unset = _UNSET,
        ontology: str | None | _Unset = _UNSET,
        protocol: str | None | _Unset = _UNSET,
        conversation_id: str | None | _Unset = _UNSET,
        reply_with: str | None | _Unset = _UNSET,
        in_reply_to: str | None | _Unset = _UNSET,
        content: str | bytes | None | _Unset = _UNSET,
    ) -> None:
        given: tuple[tuple[str, object], ...] = (
            ("performative", performative),
            ("sender", sender),
            ("language", language),
            ("encoding", encoding),
            ("ontology", ontology),
            ("protocol", protocol),
            ("conversation_id", conversation_id),
            ("reply_with", reply_with),
            ("in_reply_to", in_reply_to),
            ("content", content),
        )
        checks = tuple((f, v) for f, v in given if v is not _UNSET)
        wanted_receiver = receiver if receiver is not _UNSET else None
        parts = [f"{f}={v!r}" for f, v in checks]
        if wanted_receiver is not None:
            parts.append(f"receiver={wanted_receiver!r}")
        self._description = f"MessageTemplate({', '.join(parts)})"
        self._predicate = _field_predicate(checks, wanted_receiver)

    @classmethod
    def _from(cls, predicate: Predicate, description: str) -> MessageTemplate:
        template = cls.__new__(cls)
        template._predicate = predicate
        template._description = description
        return template

    @classmethod
    def custom(cls, predicate: Predicate, name: str | None = None) -> MessageTemplate:
        """A template that matches when ``predicate(msg)`` is true.

        The predicate must be a pure function of the message; it is named by
        ``name`` (default: its ``__name__``) in the template's repr.
        """
        label = name if name is not None else getattr(predicate, "__name__", "predicate")
        return cls._from(predicate, f"custom({label})")

    @classmethod
    def any(cls) -> MessageTemplate:
        """The template every message matches."""
        return cls._from(lambda msg: True, "any()")

    def match(self, msg: ACLMessage) -> bool:
        """Whether ``msg`` satisfies this template."""
        return self._predicate(msg)

    __call__ = match

    def __and__(self, other: MessageTemplate) -> MessageTemplate:
        a, b = self._predicate, other._predicate
        return MessageTemplate._from(
            lambda msg: a(msg) and b(msg), f"({self._description} & {other._description})"
        )

    def __or__(self, other: MessageTemplate) -> MessageTemplate:
        a, b = self._predicate, other._predicate
        return MessageTemplate._from(
            lambda msg: a(msg) or b(msg), f"({self._description} | {other._description})"
        )

    def __invert__(self) -> MessageTemplate:
        a = self._predicate
        return MessageTemplate._from(lambda msg: not a(msg), f"~{self._description}")

    def __repr__(self) -> str:
        return self._description


def _field_predicate(checks: tuple[tuple[str, object], ...], receiver: object) -> Predicate:
    if receiver is None and len(checks) == 1:
        ((name, wanted),) = checks
        return lambda msg: bool(getattr(msg, name) == wanted)

    def predicate(msg: ACLMessage) -> bool:
        for name, wanted in checks:
            if getattr(msg, name) != wanted:
                return False
        return receiver is None or receiver in msg.receivers

    return predicate
