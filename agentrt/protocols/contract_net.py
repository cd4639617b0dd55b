"""FIPA-Contract-Net and FIPA-Iterated-Contract-Net, initiator and responder.

::

    initiator                          responders (n)
      CFP ─────────────────────────────▶            (reply_by: the proposal deadline)
          ◀───────────────────────────── PROPOSE | REFUSE | NOT_UNDERSTOOD
      decide(round):
        Accept(...)  → ACCEPT_PROPOSAL to the chosen, REJECT_PROPOSAL to the rest
        Iterate(...) → a revised CFP to a subset, REJECT_PROPOSAL to the rest
          ◀───────────────────────────── INFORM | FAILURE    (from the accepted)

Responders that miss the proposal deadline are in the round's ``timed_out``
when :meth:`ContractNetInitiator.decide` runs; a proposal that comes later is
late (ignored, reported).
"""

from __future__ import annotations

import math
from collections.abc import Awaitable, Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage, Content
from agentrt.acl.performative import Performative
from agentrt.protocols._exceptions import ProtocolError
from agentrt.protocols.conversation import Initiator, Responder, check_opening
from agentrt.protocols.timebase import TimeBase

__all__ = [
    "Accept",
    "AcceptHandler",
    "CfpHandler",
    "ContractNetInitiator",
    "ContractNetResponder",
    "ContractNetResult",
    "Decider",
    "Decision",
    "Iterate",
    "RejectHandler",
    "Round",
]

P = Performative
CONTRACT_NET = "fipa-contract-net"
ITERATED_CONTRACT_NET = "fipa-iterated-contract-net"
_ANSWERS = frozenset({P.PROPOSE, P.REFUSE, P.NOT_UNDERSTOOD})
_ROUND_REPLIES = _ANSWERS | {P.FAILURE}  # FAILURE: the responder broke
_RESULTS = frozenset({P.INFORM, P.FAILURE})


@final
@dataclass(frozen=True, slots=True)
class Round:
    """What one call for proposals brought in, handed to :meth:`ContractNetInitiator.decide`.

    Attributes:
        number: 1 for the first CFP, then 2, 3, ... for revised CFPs.
        cfp: the CFP as sent.
        proposals: the PROPOSE messages, in arrival order.
        refusals: the REFUSE messages.
        not_understood: the NOT_UNDERSTOOD messages.
        failures: FAILUREs (a broken responder, or the platform's "agent not found").
        timed_out: responders that did not answer by the deadline.
    """

    number: int
    cfp: ACLMessage
    proposals: tuple[ACLMessage, ...]
    refusals: tuple[ACLMessage, ...]
    not_understood: tuple[ACLMessage, ...]
    failures: tuple[ACLMessage, ...]
    timed_out: tuple[AID, ...]


@final
@dataclass(frozen=True, slots=True)
class Accept:
    """Accept these proposals (ACCEPT_PROPOSAL) and reject every other one.

    Attributes:
        proposals: proposals of the round being decided (none: reject all);
            kept as a tuple.
        content: the ACCEPT_PROPOSAL content (``None``: none).
    """

    proposals: Sequence[ACLMessage] = ()
    content: Content | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "proposals", tuple(self.proposals))


@final
@dataclass(frozen=True, slots=True)
class Iterate:
    """Send a revised CFP to the senders of ``proposals``; reject every other proposal.

    Only an initiator created with ``iterated=True`` may iterate.

    Attributes:
        proposals: the proposals whose senders get the new CFP (at least one);
            kept as a tuple.
        content: the revised CFP's content.
        timeout: seconds for the new proposals (default: as long as round 1 had).
    """

    proposals: Sequence[ACLMessage]
    content: Content | None = None
    timeout: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "proposals", tuple(self.proposals))


Decision = Accept | Iterate
"""What :meth:`ContractNetInitiator.decide` returns."""

Decider = Callable[[Round], Awaitable[Decision]]
"""A callback that decides a round."""


@final
@dataclass(frozen=True, slots=True)
class ContractNetResult:
    """How a Contract Net ended.

    Attributes:
        conversation_id: the conversation.
        rounds: every round, in order (more than one only when iterated).
        accepted: the proposals accepted (of the last round).
        rejected: every proposal rejected, over all rounds.
        informs: the winners' INFORMs.
        failures: the winners' FAILUREs and the platform's "agent not found" ones.
        timed_out: responders that missed any deadline (proposal or result).
        late: replies that came after their deadline, ignored.
        unexpected: messages that fit no step, answered NOT_UNDERSTOOD.
    """

    conversation_id: str
    rounds: tuple[Round, ...]
    accepted: tuple[ACLMessage, ...]
    rejected: tuple[ACLMessage, ...]
    informs: tuple[ACLMessage, ...]
    failures: tuple[ACLMessage, ...]
    timed_out: tuple[AID, ...]
    late: tuple[ACLMessage, ...]
    unexpected: tuple[ACLMessage, ...]


class ContractNetInitiator(Initiator[ContractNetResult]):
    """Calls for proposals, decides, awards; awaits a :class:`ContractNetResult`.

    Give ``decide=`` or override :meth:`decide`. ::

        async def cheapest(round: Round) -> Decision:
            return Accept([min(round.proposals, key=lambda p: float(str(p.content)))])

        cfp = ACLMessage(Performative.CFP, receivers=(AID("a"), AID("b")), content="haul")
        initiator = ContractNetInitiator(cfp, timeout=1.0, decide=cheapest)
        result = await initiator.start(agent).result()
    """

    _sends = frozenset({P.CFP, P.ACCEPT_PROPOSAL, P.REJECT_PROPOSAL})

    def __init__(
        self,
        cfp: ACLMessage,
        *,
        timeout: float | None = None,
        result_timeout: float | None = None,
        decide: Decider | None = None,
        iterated: bool = False,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the call (it goes out when the behaviour runs).

        Args:
            cfp: the CFP, with receivers and content; its ``conversation_id``
                is kept when set.
            timeout: seconds (container clock) for proposals, unless
                ``cfp.reply_by`` sets the deadline.
            result_timeout: seconds for the winners' INFORM / FAILURE
                (default: as long as proposals had).
            decide: the decision callback (or override :meth:`decide`).
            iterated: run FIPA-Iterated-Contract-Net (allows :class:`Iterate`).
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: not a CFP, no receivers, no deadline, or no decision.
        """
        check_opening("ContractNetInitiator", cfp, (P.CFP,), timeout)
        if decide is None and type(self).decide is ContractNetInitiator.decide:
            raise ProtocolError("ContractNetInitiator: give decide= or override decide()")
        super().__init__(
            protocol=ITERATED_CONTRACT_NET if iterated else CONTRACT_NET,
            conversation_id=cfp.conversation_id,
            time_base=time_base,
            linger=linger,
            name=name,
        )
        self.cfp = cfp
        self.iterated = iterated
        self._timeout = timeout
        self._result_timeout = result_timeout
        self._decide = decide
        self._round_length = 0.0
        self._rounds: list[Round] = []
        self._current: ACLMessage | None = None
        self._answers: dict[Performative, list[ACLMessage]] = {}
        self._round_timed_out: list[AID] = []
        self._collecting = False
        self._accepted: tuple[ACLMessage, ...] = ()
        self._rejected: list[ACLMessage] = []
        self._informs: list[ACLMessage] = []
        self._failures: list[ACLMessage] = []

    async def decide(self, round: Round) -> Decision:
        """Choose what to do with a round's proposals (default: the ``decide`` callback)."""
        assert self._decide is not None
        return await self._decide(round)

    def _missed(self, step: str, responders: tuple[AID, ...]) -> None:
        if step == "propose":
            self._round_timed_out.extend(responders)

    async def _open(self) -> None:
        deadline = self._deadline(self.cfp.reply_by, self._timeout)
        self._round_length = max(0.0, deadline - self.clock.now())
        await self._call(self.cfp.receivers, self.cfp.content, deadline)

    async def _call(
        self, receivers: Iterable[AID], content: Content | None, deadline: float
    ) -> None:
        token = self._token()
        receivers = tuple(receivers)
        cfp = self.cfp.replace(
            receivers=receivers,
            content=content,
            protocol=self.protocol,
            conversation_id=self.conversation_id,
            reply_with=token,
            in_reply_to=None,
            reply_by=self.time_base.to_datetime(deadline),
        )
        self._current = cfp
        self._answers = {P.PROPOSE: [], P.REFUSE: [], P.NOT_UNDERSTOOD: [], P.FAILURE: []}
        self._round_timed_out = []
        self._collecting = True
        self._expect(receivers, token, "propose", _ROUND_REPLIES, deadline)
        await self.send(cfp)

    async def _take(self, step: str, responder: AID, msg: ACLMessage) -> None:
        if step == "propose":
            self._answers[msg.performative].append(msg)
        elif msg.performative is P.INFORM:
            self._informs.append(msg)
        else:
            self._failures.append(msg)

    async def _progress(self) -> None:
        if not self._collecting or self._awaiting("propose"):
            return
        self._collecting = False
        assert self._current is not None
        answers = self._answers
        self._failures.extend(answers[P.FAILURE])
        round = Round(
            number=len(self._rounds) + 1,
            cfp=self._current,
            proposals=tuple(answers[P.PROPOSE]),
            refusals=tuple(answers[P.REFUSE]),
            not_understood=tuple(answers[P.NOT_UNDERSTOOD]),
            failures=tuple(answers[P.FAILURE]),
            timed_out=tuple(self._round_timed_out),
        )
        self._rounds.append(round)
        decision = await self.decide(round)
        chosen = _check(decision, round, self.iterated)
        for proposal in round.proposals:
            if proposal not in chosen:
                self._rejected.append(proposal)
                await self.send(proposal.create_reply(P.REJECT_PROPOSAL))
        if isinstance(decision, Iterate):
            length = decision.timeout if decision.timeout is not None else self._round_length
            senders = tuple(dict.fromkeys(p.sender for p in chosen if p.sender is not None))
            await self._call(senders, decision.content, self.clock.now() + length)
            return
        self._accepted = chosen
        length = self._result_timeout if self._result_timeout is not None else self._round_length
        deadline = self.clock.now() + length
        for proposal in chosen:
            token = self._token()
            assert proposal.sender is not None
            self._expect((proposal.sender,), token, "result", _RESULTS, deadline)
            await self.send(
                proposal.create_reply(P.ACCEPT_PROPOSAL, decision.content, reply_with=token)
            )

    def _build_result(self) -> ContractNetResult:
        return ContractNetResult(
            conversation_id=self.conversation_id,
            rounds=tuple(self._rounds),
            accepted=self._accepted,
            rejected=tuple(self._rejected),
            informs=tuple(self._informs),
            failures=tuple(self._failures),
            timed_out=tuple(self._timed_out),
            late=tuple(self._late),
            unexpected=tuple(self._unexpected),
        )


def _check(decision: object, round: Round, iterated: bool) -> tuple[ACLMessage, ...]:
    if not isinstance(decision, Accept | Iterate):
        raise ProtocolError(f"decide: expected Accept or Iterate, got {decision!r}")
    if isinstance(decision, Iterate):
        if not iterated:
            raise ProtocolError("decide: Iterate needs ContractNetInitiator(iterated=True)")
        if not decision.proposals:
            raise ProtocolError("decide: Iterate needs at least one proposal")
    chosen = tuple(dict.fromkeys(decision.proposals))
    for proposal in chosen:
        if proposal not in round.proposals:
            raise ProtocolError(f"decide: not a proposal of round {round.number}: {proposal!r}")
    return chosen


CfpHandler = Callable[[ACLMessage], Awaitable[ACLMessage]]
"""A responder's answer to a CFP: PROPOSE, REFUSE or NOT_UNDERSTOOD."""

AcceptHandler = Callable[[ACLMessage, ACLMessage], Awaitable[ACLMessage]]
"""A responder's work on an accepted proposal ``(accept, proposal)``: INFORM or FAILURE."""

RejectHandler = Callable[[ACLMessage, ACLMessage], Awaitable[None]]
"""Told that a proposal was rejected ``(reject, proposal)``."""


@final
@dataclass(slots=True)
class _Open:
    cfp: ACLMessage
    proposal: ACLMessage
    expires: float


class ContractNetResponder(Responder):
    """Answers CFPs (plain and iterated) through hooks or callbacks.

    Give ``on_cfp=`` or override :meth:`handle_cfp`; :meth:`handle_accept`
    defaults to an INFORM with no content. A proposal it made is kept until
    accepted, rejected, superseded by a revised CFP, or ``proposal_ttl``
    seconds pass. Concurrent conversations (any initiators) never mix: each
    is keyed by initiator and ``conversation_id``, and an ACCEPT or REJECT
    must answer the proposal's ``reply_with``.
    """

    def __init__(
        self,
        *,
        on_cfp: CfpHandler | None = None,
        on_accept: AcceptHandler | None = None,
        on_reject: RejectHandler | None = None,
        proposal_ttl: float = 60.0,
        name: str | None = None,
    ) -> None:
        """Configure the responder.

        Args:
            on_cfp: answers a CFP (see :meth:`handle_cfp`).
            on_accept: does the work of an accepted proposal.
            on_reject: told of a rejected proposal.
            proposal_ttl: seconds (container clock) a proposal stays open.
            name: for logs.

        Raises:
            ProtocolError: no ``on_cfp`` and no ``handle_cfp`` override.
        """
        if on_cfp is None and type(self).handle_cfp is ContractNetResponder.handle_cfp:
            raise ProtocolError("ContractNetResponder: give on_cfp= or override handle_cfp()")
        super().__init__(
            protocols=(CONTRACT_NET, ITERATED_CONTRACT_NET),
            performatives=(P.CFP, P.ACCEPT_PROPOSAL, P.REJECT_PROPOSAL),
            name=name,
        )
        self._on_cfp = on_cfp
        self._on_accept = on_accept
        self._on_reject = on_reject
        self.proposal_ttl = proposal_ttl
        self._open: dict[tuple[AID | None, str | None], _Open] = {}
        self._proposals = 0

    async def handle_cfp(self, cfp: ACLMessage) -> ACLMessage:
        """Answer a CFP with PROPOSE, REFUSE or NOT_UNDERSTOOD (default: ``on_cfp``)."""
        assert self._on_cfp is not None
        return await self._on_cfp(cfp)

    async def handle_accept(self, accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
        """Do the awarded work; answer INFORM or FAILURE (default: ``on_accept``, else INFORM)."""
        if self._on_accept is not None:
            return await self._on_accept(accept, proposal)
        return accept.create_reply(P.INFORM)

    async def handle_reject(self, reject: ACLMessage, proposal: ACLMessage) -> None:
        """Told that ``proposal`` was rejected (default: ``on_reject``, else nothing)."""
        if self._on_reject is not None:
            await self._on_reject(reject, proposal)

    @property
    def open_proposals(self) -> int:
        """How many of its proposals await an answer."""
        return len(self._open)

    async def run(self) -> None:
        """Handle one message, or forget the proposals whose time is up."""
        expires = min((o.expires for o in self._open.values()), default=math.inf)
        timeout = None if expires == math.inf else max(0.0, expires - self.clock.now())
        msg = await self.receive(timeout)
        if msg is None:
            now = self.clock.now()
            for key in [k for k, o in self._open.items() if o.expires <= now]:
                del self._open[key]
            return
        key = (msg.sender, msg.conversation_id)
        if msg.performative is P.CFP:
            await self._answer_cfp(key, msg)
            return
        state = self._open.get(key)
        if state is None or msg.in_reply_to != state.proposal.reply_with:
            await self._reject(msg, "no open proposal in this conversation")
            return
        del self._open[key]
        if msg.performative is P.REJECT_PROPOSAL:
            try:
                await self.handle_reject(msg, state.proposal)
            except Exception as exc:
                self.agent.log.error("handle_reject raised", responder=self.name, exc_info=exc)
            return
        try:
            result: ACLMessage | None = await self.handle_accept(msg, state.proposal)
        except Exception as exc:
            await self.send(self._failed(msg, "handle_accept", exc))
            return
        await self.send(self._checked(msg, result, _RESULTS, "handle_accept"))

    async def _answer_cfp(self, key: tuple[AID | None, str | None], cfp: ACLMessage) -> None:
        self._open.pop(key, None)  # a revised CFP supersedes the earlier proposal
        try:
            answer: ACLMessage | None = await self.handle_cfp(cfp)
        except Exception as exc:
            await self.send(self._failed(cfp, "handle_cfp", exc))
            return
        reply = self._checked(cfp, answer, _ANSWERS, "handle_cfp")
        if reply.performative is P.PROPOSE:
            self._proposals += 1
            reply = reply.replace(
                reply_with=f"{cfp.conversation_id}.{self.agent.name}.{self._proposals}"
            )
            self._open[key] = _Open(cfp, reply, self.clock.now() + self.proposal_ttl)
        await self.send(reply)
