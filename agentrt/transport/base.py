"""The contract between a container and the transport that carries its messages.

A :class:`~agentrt.Container` talks to exactly this Protocol, so the
:class:`~agentrt.transport.InMemoryTransport` (one process) and the zenoh
transport (many processes) are interchangeable.

**Threading.** Every method is called on the event-loop thread, and a
transport calls every ``deliver`` callback and feeds every subscription on that
thread too (a transport whose network library calls back on foreign threads
hands each item to the loop, e.g. with ``loop.call_soon_threadsafe``).

**Delivery.** ``send`` hands the message to the inbox of each receiver. Per
(sender, receiver) pair messages arrive in the order they were sent; there is
no order across senders. Delivery is at most once; a transport that cannot
decode bytes it received logs the error (naming what was wrong) and drops them.
``send`` returns the receivers that have no live inbox anywhere on the
platform; the caller (the sending agent) then hands its sender a FIPA
``FAILURE`` built by :func:`undeliverable`.

**Ownership.** Whoever constructs a transport closes it with ``aclose()``:
a container closes the in-memory transport it made itself, never one passed
in. ``aclose`` ends every open subscription (readers see ``EndOfStream``),
drops every inbox, and is idempotent; other methods raise
:class:`TransportClosedError` afterwards. ``deliver`` callbacks must not block
or raise; they are called synchronously and must return quickly.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.transport.directory import WhitePages, YellowPages

__all__ = ["Deliver", "Transport", "undeliverable"]

Deliver = Callable[[ACLMessage], None]
"""An inbox: called on the loop thread with each message for one agent."""


class Transport(Protocol):
    """Moves ACL messages between agents and provides the platform's directory."""

    @property
    def ams(self) -> WhitePages:
        """The white pages of the platform this transport reaches."""
        ...

    @property
    def df(self) -> YellowPages:
        """The yellow pages of the platform this transport reaches."""
        ...

    async def bind(self, aid: AID, deliver: Deliver) -> None:
        """Open the inbox of ``aid``: from now on messages for it go to ``deliver``.

        The container registers the agent in the white pages first, so a name
        is refused there (``AgentNameInUseError``) before any inbox exists.

        Raises:
            AgentNameInUseError: when ``aid`` already has an inbox here.
        """
        ...

    async def unbind(self, aid: AID) -> None:
        """Close the inbox of ``aid``; messages for it become undeliverable."""
        ...

    async def send(self, msg: ACLMessage) -> tuple[AID, ...]:
        """Deliver ``msg`` to each of ``msg.receivers``.

        ``msg.sender`` is set and every receiver names its platform. Returns
        the receivers known to have no live inbox (in receiver order).
        """
        ...

    async def aclose(self) -> None:
        """Release everything; idempotent."""
        ...


def undeliverable(msg: ACLMessage, receiver: AID) -> ACLMessage:
    """The FIPA ``FAILURE`` the platform sends back when ``receiver`` does not exist.

    It comes from the platform's AMS (``ams@platform``), answers ``msg``
    (same conversation and protocol, ``in_reply_to = msg.reply_with``) and says
    why in the FIPA SL form JADE uses::

        ((action (agent-identifier :name ams@p) (ACLMessage))
         (MTS-error (agent-identifier :name x@p) (internal-error "agent not found")))

    Raises:
        ValueError: when ``msg`` has no sender.
    """
    if msg.sender is None:
        raise ValueError("undeliverable: the message has no sender")
    ams = AID("ams", receiver.platform or msg.sender.platform)
    content = (
        f"((action (agent-identifier :name {ams}) (ACLMessage)) "
        f'(MTS-error (agent-identifier :name {receiver}) (internal-error "agent not found")))'
    )
    return ACLMessage(
        performative=Performative.FAILURE,
        sender=ams,
        receivers=(msg.sender,),
        content=content,
        language="fipa-sl",
        ontology="FIPA-Agent-Management",
        protocol=msg.protocol,
        conversation_id=msg.conversation_id,
        in_reply_to=msg.reply_with,
    )
