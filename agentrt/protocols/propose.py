"""FIPA-Propose, initiator and responder.

::

    initiator               responder
      PROPOSE ──────────────▶
              ◀────────────── ACCEPT_PROPOSAL | REJECT_PROPOSAL | NOT_UNDERSTOOD
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from dataclasses import dataclass
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.protocols._exceptions import ProtocolError
from agentrt.protocols.conversation import Initiator, Responder, check_opening
from agentrt.protocols.timebase import TimeBase

__all__ = ["ProposalHandler", "ProposeInitiator", "ProposeResponder", "ProposeResult"]

P = Performative
PROPOSE = "fipa-propose"
_ANSWERS = frozenset({P.ACCEPT_PROPOSAL, P.REJECT_PROPOSAL, P.NOT_UNDERSTOOD})

ProposalHandler = Callable[[ACLMessage], Awaitable[ACLMessage]]
"""A responder's answer to a proposal: ACCEPT_PROPOSAL, REJECT_PROPOSAL or NOT_UNDERSTOOD."""


@final
@dataclass(frozen=True, slots=True)
class ProposeResult:
    """How a Propose conversation ended.

    Attributes:
        conversation_id: the conversation.
        accepted: the ACCEPT_PROPOSAL answers.
        rejected: the REJECT_PROPOSAL answers.
        not_understood: the NOT_UNDERSTOOD answers.
        failures: FAILUREs (a broken responder, or the platform's "agent not found").
        timed_out: responders that did not answer by the deadline.
        late: answers that came after the deadline, ignored.
        unexpected: messages that fit no step, answered NOT_UNDERSTOOD.
    """

    conversation_id: str
    accepted: tuple[ACLMessage, ...]
    rejected: tuple[ACLMessage, ...]
    not_understood: tuple[ACLMessage, ...]
    failures: tuple[ACLMessage, ...]
    timed_out: tuple[AID, ...]
    late: tuple[ACLMessage, ...]
    unexpected: tuple[ACLMessage, ...]


class ProposeInitiator(Initiator[ProposeResult]):
    """Proposes to its receivers; awaits a :class:`ProposeResult`."""

    _sends = frozenset({P.PROPOSE})

    def __init__(
        self,
        proposal: ACLMessage,
        *,
        timeout: float | None = None,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the conversation (it starts when the behaviour runs).

        Args:
            proposal: the PROPOSE, with receivers and content.
            timeout: seconds (container clock) for the answers, unless
                ``proposal.reply_by`` sets the deadline.
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: not a PROPOSE, no receivers, or no deadline.
        """
        check_opening("ProposeInitiator", proposal, (P.PROPOSE,), timeout)
        super().__init__(
            protocol=PROPOSE,
            conversation_id=proposal.conversation_id,
            time_base=time_base,
            linger=linger,
            name=name,
        )
        self.proposal = proposal
        self._timeout = timeout
        self._answers: dict[Performative, list[ACLMessage]] = {
            p: [] for p in (*_ANSWERS, P.FAILURE)
        }

    async def _open(self) -> None:
        msg = self.proposal
        deadline = self._deadline(msg.reply_by, self._timeout)
        token = self._token()
        self._expect(msg.receivers, token, "answer", _ANSWERS | {P.FAILURE}, deadline)
        await self.send(
            msg.replace(
                protocol=self.protocol,
                conversation_id=self.conversation_id,
                reply_with=token,
                reply_by=self.time_base.to_datetime(deadline),
            )
        )

    async def _take(self, step: str, responder: AID, msg: ACLMessage) -> None:
        self._answers[msg.performative].append(msg)

    def _build_result(self) -> ProposeResult:
        answers = self._answers
        return ProposeResult(
            conversation_id=self.conversation_id,
            accepted=tuple(answers[P.ACCEPT_PROPOSAL]),
            rejected=tuple(answers[P.REJECT_PROPOSAL]),
            not_understood=tuple(answers[P.NOT_UNDERSTOOD]),
            failures=tuple(answers[P.FAILURE]),
            timed_out=tuple(self._timed_out),
            late=tuple(self._late),
            unexpected=tuple(self._unexpected),
        )


class ProposeResponder(Responder):
    """Answers proposals through :meth:`handle_proposal` (override, or pass ``on_proposal``)."""

    def __init__(self, *, on_proposal: ProposalHandler | None = None, name: str | None = None):
        """Configure the responder.

        Raises:
            ProtocolError: no ``on_proposal`` and no ``handle_proposal`` override.
        """
        if on_proposal is None and type(self).handle_proposal is ProposeResponder.handle_proposal:
            raise ProtocolError("ProposeResponder: give on_proposal= or override handle_proposal()")
        super().__init__(protocols=(PROPOSE,), performatives=(P.PROPOSE,), name=name)
        self._on_proposal = on_proposal

    async def handle_proposal(self, proposal: ACLMessage) -> ACLMessage:
        """Answer ACCEPT_PROPOSAL, REJECT_PROPOSAL or NOT_UNDERSTOOD (default: ``on_proposal``)."""
        assert self._on_proposal is not None
        return await self._on_proposal(proposal)

    async def run(self) -> None:
        """Answer one proposal."""
        proposal = await self.receive()
        assert proposal is not None
        try:
            answer: ACLMessage | None = await self.handle_proposal(proposal)
        except Exception as exc:
            await self.send(self._failed(proposal, "handle_proposal", exc))
            return
        await self.send(self._checked(proposal, answer, _ANSWERS, "handle_proposal"))
