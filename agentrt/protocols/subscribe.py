"""FIPA-Subscribe, initiator and responder.

::

    initiator                 responder
      SUBSCRIBE ──────────────▶
                ◀────────────── AGREE | REFUSE | NOT_UNDERSTOOD
                ◀────────────── INFORM ... (each time the subject changes)
      CANCEL ─────────────────▶
                ◀────────────── INFORM (cancelled) | FAILURE

The responder's agent calls :meth:`SubscriptionResponder.notify` whenever the
subject changes. The initiator runs until :meth:`SubscriptionInitiator.cancel`
(or until every responder refused, failed or timed out); INFORMs in flight
when it cancels are late (ignored, reported).
"""

from __future__ import annotations

import math
from collections.abc import Awaitable, Callable, Iterable
from dataclasses import dataclass
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage, Content
from agentrt.acl.performative import Performative
from agentrt.protocols.conversation import Initiator, Responder, check_opening
from agentrt.protocols.timebase import TimeBase

__all__ = [
    "SubscribeHandler",
    "SubscriptionInitiator",
    "SubscriptionResponder",
    "SubscriptionResult",
]

P = Performative
SUBSCRIBE = "fipa-subscribe"
_RESPONSES = frozenset({P.AGREE, P.REFUSE, P.NOT_UNDERSTOOD, P.FAILURE, P.INFORM})
_UPDATES = frozenset({P.INFORM, P.FAILURE})

SubscribeHandler = Callable[[ACLMessage], Awaitable[ACLMessage]]
"""A responder's answer to a SUBSCRIBE: AGREE, REFUSE or NOT_UNDERSTOOD."""


@final
@dataclass(frozen=True, slots=True)
class SubscriptionResult:
    """How a subscription ended.

    Attributes:
        conversation_id: the conversation.
        agreed: the AGREE messages.
        refused: the REFUSE messages.
        not_understood: the NOT_UNDERSTOOD messages.
        informs: every INFORM about the subject, in arrival order.
        failures: FAILUREs (a responder ended the subscription, or the
            platform's "agent not found").
        cancelled: responders that confirmed the CANCEL.
        timed_out: responders that missed a deadline (the answer to
            SUBSCRIBE or to CANCEL).
        late: messages that came after their step closed, ignored.
        unexpected: messages that fit no step, answered NOT_UNDERSTOOD.
    """

    conversation_id: str
    agreed: tuple[ACLMessage, ...]
    refused: tuple[ACLMessage, ...]
    not_understood: tuple[ACLMessage, ...]
    informs: tuple[ACLMessage, ...]
    failures: tuple[ACLMessage, ...]
    cancelled: tuple[AID, ...]
    timed_out: tuple[AID, ...]
    late: tuple[ACLMessage, ...]
    unexpected: tuple[ACLMessage, ...]


class SubscriptionInitiator(Initiator[SubscriptionResult]):
    """Subscribes to a subject; :meth:`on_inform` sees each update; ends after :meth:`cancel`."""

    _sends = frozenset({P.SUBSCRIBE, P.CANCEL})

    def __init__(
        self,
        subscribe: ACLMessage,
        *,
        timeout: float | None = None,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the subscription (it is sent when the behaviour runs).

        Args:
            subscribe: the SUBSCRIBE, with receivers and the subject as content.
            timeout: seconds (container clock) for the answer to SUBSCRIBE,
                unless ``subscribe.reply_by`` sets it, and for the answer to CANCEL.
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: not a SUBSCRIBE, no receivers, or no deadline.
        """
        check_opening("SubscriptionInitiator", subscribe, (P.SUBSCRIBE,), timeout)
        super().__init__(
            protocol=SUBSCRIBE,
            conversation_id=subscribe.conversation_id,
            time_base=time_base,
            linger=linger,
            name=name,
        )
        self.subscribe = subscribe
        self._timeout = timeout
        self._cancel_delay = 0.0
        self._by: dict[Performative, list[ACLMessage]] = {p: [] for p in _RESPONSES}
        self._cancelled: list[AID] = []

    async def on_inform(self, inform: ACLMessage) -> None:
        """Called with each INFORM about the subject."""

    async def cancel(self) -> None:
        """End the subscription: CANCEL goes to every responder still subscribed.

        Safe from any behaviour of the agent, and idempotent; it returns at
        once (``await`` :meth:`result` for the end). The request travels as a
        CANCEL from the agent to itself in this conversation, so the
        initiator's own task does the work, in order with the replies.
        """
        if self.done:
            return
        agent = self.agent
        await agent.send(
            ACLMessage(P.CANCEL, receivers=(agent.aid,), conversation_id=self.conversation_id)
        )

    async def _open(self) -> None:
        msg = self.subscribe
        deadline = self._deadline(msg.reply_by, self._timeout)
        self._cancel_delay = (
            self._timeout if self._timeout is not None else max(0.0, deadline - self.clock.now())
        )
        token = self._token()
        self._expect(msg.receivers, token, "response", _RESPONSES, deadline)
        await self.send(
            msg.replace(
                protocol=self.protocol,
                conversation_id=self.conversation_id,
                reply_with=token,
                reply_by=self.time_base.to_datetime(deadline),
            )
        )

    async def _dispatch(self, msg: ACLMessage) -> None:
        if (
            msg.performative is P.CANCEL
            and msg.sender == self.agent.aid
            and msg.in_reply_to is None
            and msg.protocol is None
        ):
            await self._send_cancel()
            return
        await super()._dispatch(msg)

    async def _send_cancel(self) -> None:
        keys = self._awaited_keys("response") + self._awaited_keys("subscribed")
        if not keys:
            return
        for key in keys:
            self._close(key)
        responders = tuple(dict.fromkeys(aid for aid, _ in keys))
        token = self._token()
        self._expect(responders, token, "cancel", _UPDATES, self.clock.now() + self._cancel_delay)
        await self.send(
            ACLMessage(
                P.CANCEL,
                receivers=responders,
                content=self.subscribe.content,
                language=self.subscribe.language,
                ontology=self.subscribe.ontology,
                protocol=self.protocol,
                conversation_id=self.conversation_id,
                reply_with=token,
            )
        )

    async def _take(self, step: str, responder: AID, msg: ACLMessage) -> None:
        act = msg.performative
        if step == "cancel":
            if act is P.INFORM:
                self._cancelled.append(responder)
            else:
                self._by[P.FAILURE].append(msg)
            return
        self._by[act].append(msg)
        if act is P.AGREE or act is P.INFORM:
            token = msg.in_reply_to
            assert token is not None
            self._expect((responder,), token, "subscribed", _UPDATES, math.inf)
        if act is P.INFORM:
            await self.on_inform(msg)

    def _build_result(self) -> SubscriptionResult:
        by = self._by
        return SubscriptionResult(
            conversation_id=self.conversation_id,
            agreed=tuple(by[P.AGREE]),
            refused=tuple(by[P.REFUSE]),
            not_understood=tuple(by[P.NOT_UNDERSTOOD]),
            informs=tuple(by[P.INFORM]),
            failures=tuple(by[P.FAILURE]),
            cancelled=tuple(self._cancelled),
            timed_out=tuple(self._timed_out),
            late=tuple(self._late),
            unexpected=tuple(self._unexpected),
        )


class SubscriptionResponder(Responder):
    """Keeps subscriptions and informs every subscriber on :meth:`notify`.

    :meth:`handle_subscribe` (or ``on_subscribe``) decides; the default agrees
    to every subscription. A CANCEL ends the sender's subscription in that
    conversation and is confirmed with an INFORM.
    """

    def __init__(self, *, on_subscribe: SubscribeHandler | None = None, name: str | None = None):
        """Configure the responder."""
        super().__init__(protocols=(SUBSCRIBE,), performatives=(P.SUBSCRIBE, P.CANCEL), name=name)
        self._on_subscribe = on_subscribe
        self._subscriptions: dict[tuple[AID | None, str | None], ACLMessage] = {}

    @property
    def subscriptions(self) -> tuple[ACLMessage, ...]:
        """The SUBSCRIBE messages of the live subscriptions, oldest first."""
        return tuple(self._subscriptions.values())

    async def handle_subscribe(self, subscribe: ACLMessage) -> ACLMessage:
        """Answer AGREE, REFUSE or NOT_UNDERSTOOD (default: ``on_subscribe``, else AGREE)."""
        if self._on_subscribe is not None:
            return await self._on_subscribe(subscribe)
        return subscribe.create_reply(P.AGREE)

    async def on_cancel(self, subscribe: ACLMessage) -> None:
        """Called when the subscription made by ``subscribe`` is cancelled."""

    async def notify(
        self, content: Content | None, *, to: Iterable[ACLMessage] | None = None
    ) -> int:
        """Send an INFORM with ``content`` to each subscriber (or those of ``to``).

        Call it from any behaviour of the agent whenever the subject changes.

        Returns:
            how many INFORMs were sent.
        """
        targets = tuple(self._subscriptions.values()) if to is None else tuple(to)
        for subscribe in targets:
            await self.send(subscribe.create_reply(P.INFORM, content))
        return len(targets)

    async def run(self) -> None:
        """Handle one SUBSCRIBE or CANCEL."""
        msg = await self.receive()
        assert msg is not None
        key = (msg.sender, msg.conversation_id)
        if msg.performative is P.CANCEL:
            subscribe = self._subscriptions.pop(key, None)
            if subscribe is None:
                await self.send(msg.create_reply(P.FAILURE, content="no such subscription"))
                return
            await self.send(msg.create_reply(P.INFORM, content=msg.content))
            try:
                await self.on_cancel(subscribe)
            except Exception as exc:
                self.agent.log.error("on_cancel raised", responder=self.name, exc_info=exc)
            return
        try:
            answer: ACLMessage | None = await self.handle_subscribe(msg)
        except Exception as exc:
            await self.send(self._failed(msg, "handle_subscribe", exc))
            return
        allowed = (P.AGREE, P.REFUSE, P.NOT_UNDERSTOOD)
        reply = self._checked(msg, answer, allowed, "handle_subscribe")
        if reply.performative is P.AGREE:
            self._subscriptions[key] = msg
        await self.send(reply)
