"""The FIPA-ACL message as an immutable value."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import datetime
from types import MappingProxyType
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.performative import Performative

__all__ = ["ACLMessage", "Content"]

Content = str | bytes
"""Message content: text, or raw bytes (see :mod:`agentrt.acl.codec` for how bytes travel)."""

_EMPTY: Mapping[str, str] = MappingProxyType({})


@final
@dataclass(frozen=True, slots=True)
class ACLMessage:
    """A FIPA-ACL message (FIPA SC00061G) with every parameter, in snake_case.

    Messages are values: frozen, equal when every field is equal, hashable, and
    changed only by building a new one (:meth:`create_reply`, :meth:`replace`).
    Optional parameters are ``None`` when absent, which the codecs keep distinct
    from an empty string.

    Attributes:
        performative: what the sender means (the communicative act).
        sender: who sends it; :meth:`agentrt.Agent.send` fills it when ``None``.
        receivers: one or more addressees (a tuple; a list or a single AID given
            to the constructor is turned into a tuple).
        reply_to: where replies go instead of ``sender`` (empty: to the sender).
        content: the body, text or bytes.
        language: the content language (e.g. ``"fipa-sl"``, ``"json"``).
        encoding: how the content is encoded, as FIPA defines it.
        ontology: the vocabulary the content uses.
        protocol: the interaction protocol (e.g. ``"fipa-contract-net"``).
        conversation_id: ties the messages of one conversation together.
        reply_with: a token the reply carries back in ``in_reply_to``.
        in_reply_to: the ``reply_with`` of the message this answers.
        reply_by: the absolute time (timezone-aware, compared as an instant) by
            which a reply is wanted.
        user_params: user-defined parameters (FIPA ``:X-...``), a read-only
            mapping of str to str.
    """

    performative: Performative
    sender: AID | None = None
    receivers: tuple[AID, ...] = ()
    reply_to: tuple[AID, ...] = ()
    content: Content | None = None
    language: str | None = None
    encoding: str | None = None
    ontology: str | None = None
    protocol: str | None = None
    conversation_id: str | None = None
    reply_with: str | None = None
    in_reply_to: str | None = None
    reply_by: datetime | None = None
    user_params: Mapping[str, str] = field(default_factory=lambda: _EMPTY)

    def __post_init__(self) -> None:
        if type(self.performative) is not Performative:
            object.__setattr__(self, "performative", Performative(self.performative))
        if type(self.receivers) is not tuple:
            object.__setattr__(self, "receivers", _aid_tuple(self.receivers))
        if type(self.reply_to) is not tuple:
            object.__setattr__(self, "reply_to", _aid_tuple(self.reply_to))
        if self.user_params is not _EMPTY:
            object.__setattr__(self, "user_params", MappingProxyType(dict(self.user_params)))
        if self.reply_by is not None and self.reply_by.utcoffset() is None:
            raise ValueError(f"reply_by: expected a timezone-aware datetime, got {self.reply_by!r}")

    def __hash__(self) -> int:
        return hash(
            (
                self.performative,
                self.sender,
                self.receivers,
                self.reply_to,
                self.content,
                self.conversation_id,
                self.reply_with,
                self.in_reply_to,
                frozenset(self.user_params.items()),
            )
        )

    def replace(self, **changes: object) -> ACLMessage:
        """Return a copy with ``changes`` applied (field names as keywords)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]

    def with_sender(self, sender: AID) -> ACLMessage:
        """Return a copy sent by ``sender`` (the fast path of ``replace(sender=...)``)."""
        return ACLMessage(
            self.performative,
            sender,
            self.receivers,
            self.reply_to,
            self.content,
            self.language,
            self.encoding,
            self.ontology,
            self.protocol,
            self.conversation_id,
            self.reply_with,
            self.in_reply_to,
            self.reply_by,
            self.user_params,
        )

    def create_reply(
        self, performative: Performative, content: Content | None = None, **overrides: object
    ) -> ACLMessage:
        """Build the reply to this message, as FIPA and JADE do.

        The reply goes to ``reply_to`` when set, else to the sender; it keeps
        ``conversation_id``, ``protocol``, ``language``, ``encoding`` and
        ``ontology``; its ``in_reply_to`` is this message's ``reply_with``. Its
        sender is left empty for :meth:`agentrt.Agent.send` to fill.

        Args:
            performative: the reply's communicative act.
            content: the reply's content (``None``: no content).
            **overrides: any other field of the reply.

        Raises:
            ValueError: when there is nobody to reply to (no sender, no reply_to).
        """
        receivers = self.reply_to or ((self.sender,) if self.sender is not None else ())
        if not receivers:
            raise ValueError("create_reply: the message has neither reply_to nor sender")
        reply = ACLMessage(
            performative=performative,
            receivers=receivers,
            content=content,
            language=self.language,
            encoding=self.encoding,
            ontology=self.ontology,
            protocol=self.protocol,
            conversation_id=self.conversation_id,
            in_reply_to=self.reply_with,
        )
        return reply.replace(**overrides) if overrides else reply


def _aid_tuple(value: object) -> tuple[AID, ...]:
    if isinstance(value, AID):
        return (value,)
    if isinstance(value, list | tuple):
        items = tuple(value)
        for item in items:
            if not isinstance(item, AID):
                raise TypeError(f"expected AIDs, got {item!r}")
        return items
    raise TypeError(f"expected an AID or a sequence of AIDs, got {value!r}")
