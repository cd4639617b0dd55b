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
        return trusted_message(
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
        if type(performative) is not Performative:
            performative = Performative(performative)
        reply = trusted_message(
            performative,
            None,
            receivers,
            (),
            content,
            self.language,
            self.encoding,
            self.ontology,
            self.protocol,
            self.conversation_id,
            None,
            self.reply_with,
            None,
            _EMPTY,
        )
        return reply.replace(**overrides) if overrides else reply


_SLOTS = tuple(getattr(ACLMessage, f.name).__set__ for f in dataclasses.fields(ACLMessage))
(
    _set_performative,
    _set_sender,
    _set_receivers,
    _set_reply_to,
    _set_content,
    _set_language,
    _set_encoding,
    _set_ontology,
    _set_protocol,
    _set_conversation_id,
    _set_reply_with,
    _set_in_reply_to,
    _set_reply_by,
    _set_user_params,
) = _SLOTS
_new = object.__new__


def trusted_message(
    performative: Performative,
    sender: AID | None,
    receivers: tuple[AID, ...],
    reply_to: tuple[AID, ...],
    content: Content | None,
    language: str | None,
    encoding: str | None,
    ontology: str | None,
    protocol: str | None,
    conversation_id: str | None,
    reply_with: str | None,
    in_reply_to: str | None,
    reply_by: datetime | None,
    user_params: Mapping[str, str],
) -> ACLMessage:
    """Build a message from fields already in the form ``__post_init__`` gives them.

    Package-internal, for the hot paths (the JSON decoder, :meth:`ACLMessage.with_sender`):
    it skips the checks and conversions, so the caller guarantees a ``Performative``,
    tuples of AIDs, an aware ``reply_by`` and a read-only ``user_params``. About
    twice as fast as the dataclass constructor, which sets frozen fields one
    ``object.__setattr__`` at a time.
    """
    msg = _new(ACLMessage)
    _set_performative(msg, performative)
    _set_sender(msg, sender)
    _set_receivers(msg, receivers)
    _set_reply_to(msg, reply_to)
    _set_content(msg, content)
    _set_language(msg, language)
    _set_encoding(msg, encoding)
    _set_ontology(msg, ontology)
    _set_protocol(msg, protocol)
    _set_conversation_id(msg, conversation_id)
    _set_reply_with(msg, reply_with)
    _set_in_reply_to(msg, in_reply_to)
    _set_reply_by(msg, reply_by)
    _set_user_params(msg, user_params)
    return msg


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
