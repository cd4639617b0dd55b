"""The collaboration toolkit as agent behaviours: requests and decisions as ACL messages.

The toolkit's decisions are pure functions (:mod:`scheduler.collaboration`); this
module only moves them between agents, over FIPA-Contract-Net with one
participant, which has exactly the steps of the paper's exchange::

    Police-A (HelpRequester)                      Police-B (HelpResponder)
      CFP  {request}              ─────────────▶  evaluate_request
           ◀─────────────  PROPOSE {request, verdict accept}       (loss < gain)
           ◀─────────────  PROPOSE {counter-proposal, verdict counter}
           ◀─────────────  REFUSE  {verdict reject, loss}
      (a counter-proposal: reconsider)
      ACCEPT_PROPOSAL {agreed request}  ───────▶  commits, re-plans
           ◀─────────────  INFORM  {agreed request}
      commits, re-plans

Both sides then hold the same commitment (:meth:`CoordinationRequest.commitment`)
and their :class:`Planner` plans reflect it.

**Content format** (``language`` ``json``, ``ontology`` :data:`ONTOLOGY`): a JSON
object with the request's fields ``from_agent``, ``to_agent``, ``task`` (strings),
``deadline``, ``gain``, ``earliest_start_time`` (numbers). A PROPOSE adds
``verdict`` (``"accept"`` or ``"counter"``) and ``loss``; a REFUSE is
``{"verdict": "reject", "loss": number}`` or ``{"verdict": "reject", "error":
text}``. TAEMS agent labels are the agents' names (``AID.name``).

Planning is CPU-bound, so it runs through an injected ``run_in`` (by default
``asyncio.to_thread``, keeping the loop free); tests on a virtual clock pass
:func:`inline` so virtual time cannot jump while a plan is computed.
"""

from __future__ import annotations

import asyncio
import dataclasses
import json
import math
from collections.abc import Awaitable, Callable
from functools import partial
from typing import Protocol, TypeVar, final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage, Content
from agentrt.acl.performative import Performative
from agentrt.behaviours import OneShotBehaviour
from agentrt.protocols import (
    Accept,
    ContractNetInitiator,
    ContractNetResponder,
    ContractNetResult,
    Decision,
    Round,
)
from scheduler.collaboration import (
    CollaborationError,
    CoordinationRequest,
    Verdict,
    adopt,
    coordination_requests,
    evaluate_request,
    reconsider,
)
from scheduler.criteria import Criteria
from scheduler.dtc import schedule
from scheduler.result import Schedule
from taems.model import Commitment, Structure

__all__ = [
    "ONTOLOGY",
    "ContentError",
    "Exchange",
    "HelpRequester",
    "HelpResponder",
    "Planner",
    "RunIn",
    "decode_request",
    "encode_request",
    "inline",
]

P = Performative
ONTOLOGY = "agentrt-coordination"
"""The ``ontology`` of every message of the exchange."""

T = TypeVar("T")


class RunIn(Protocol):
    """How CPU-bound planning runs: ``await run_in(work)`` returns ``work()``."""

    def __call__(self, work: Callable[[], T], /) -> Awaitable[T]: ...


async def inline(work: Callable[[], T]) -> T:
    """Run ``work`` on the loop itself (tests on a virtual clock)."""
    return work()


async def _to_thread(work: Callable[[], T]) -> T:
    return await asyncio.to_thread(work)


class ContentError(ValueError):
    """A coordination message whose content is not the documented JSON object."""


_FIELDS: tuple[tuple[str, type], ...] = (
    ("from_agent", str),
    ("to_agent", str),
    ("task", str),
    ("deadline", float),
    ("gain", float),
    ("earliest_start_time", float),
)


def encode_request(request: CoordinationRequest, **extra: str | float) -> str:
    """The request as the documented JSON object (plus ``extra`` fields).

    >>> encode_request(CoordinationRequest("A", "B", "Help", 6.0, 2.0, 1.0))
    '{"from_agent": "A", "to_agent": "B", "task": "Help", "deadline": 6.0, "gain": 2.0, \
"earliest_start_time": 1.0}'
    """
    fields: dict[str, str | float] = {name: getattr(request, name) for name, _ in _FIELDS}
    fields.update(extra)
    return json.dumps(fields)


def decode_request(content: Content | None) -> CoordinationRequest:
    """Read a request from a message's content.

    Raises:
        ContentError: naming the missing or mistyped field, or the JSON error.
    """
    if content is None:
        raise ContentError("coordination content: expected a JSON object, got no content")
    try:
        data = json.loads(content)
    except (ValueError, UnicodeDecodeError) as error:
        raise ContentError(f"coordination content: not JSON ({error})") from None
    if not isinstance(data, dict):
        raise ContentError(f"coordination content: expected a JSON object, got {data!r}")
    values: dict[str, str | float] = {}
    for name, kind in _FIELDS:
        if name not in data:
            raise ContentError(f"coordination content: field {name!r} is missing")
        value = data[name]
        if kind is float:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ContentError(f"coordination content: field {name!r}: expected a number")
            if not math.isfinite(value):
                raise ContentError(f"coordination content: field {name!r}: expected finite")
            values[name] = float(value)
        elif not isinstance(value, str) or not value:
            raise ContentError(f"coordination content: field {name!r}: expected a non-empty string")
        else:
            values[name] = value
    return CoordinationRequest(
        from_agent=str(values["from_agent"]),
        to_agent=str(values["to_agent"]),
        task=str(values["task"]),
        deadline=float(values["deadline"]),
        gain=float(values["gain"]),
        earliest_start_time=float(values["earliest_start_time"]),
    )


@final
class Planner:
    """One agent's planning state: its structure, criteria, commitments and plan.

    The single owner of that state: behaviours read :attr:`plan` and
    :attr:`commitments` and change them only through :meth:`commit` (or its
    two forms :meth:`oblige` and :meth:`rely_on`) and :meth:`replan`, which keeps
    the plan in step with the commitments; the exchange follows every commitment
    it adds with one.
    """

    def __init__(
        self,
        structure: Structure,
        criteria: Criteria,
        *,
        agent: str,
        run_in: RunIn = _to_thread,
    ) -> None:
        """Create the state; call :meth:`replan` for a first plan."""
        self.structure = structure
        self.criteria = criteria
        self.agent = agent
        self._run_in = run_in
        self._commitments: list[Commitment] = []
        self._plan: Schedule | None = None

    @property
    def commitments(self) -> tuple[Commitment, ...]:
        """The commitments made and received so far, in the order agreed."""
        return tuple(self._commitments)

    @property
    def plan(self) -> Schedule | None:
        """The best schedule as of the last :meth:`replan`."""
        return self._plan

    def commit(self, commitment: Commitment) -> None:
        """Record an agreed commitment (call :meth:`replan` to act on it)."""
        self._commitments.append(commitment)

    def oblige(self, request: CoordinationRequest) -> None:
        """Commit to doing ``request`` (the helper's side).

        A nonlocal placeholder of the task that this agent owns becomes its own
        method first (:func:`scheduler.adopt`), so the plan can hold it.
        """
        self.structure = adopt(self.structure, request.task, self.agent)
        self.commit(request.commitment())

    def rely_on(self, request: CoordinationRequest) -> None:
        """Record that the helper will do ``request`` (the requester's side)."""
        self.commit(_promise(request, self.structure))

    async def run(self, work: Callable[[], T]) -> T:
        """Run CPU-bound ``work`` the way this planner was told to."""
        return await self._run_in(work)

    async def replan(self) -> Schedule | None:
        """Schedule again with the current commitments; return the new plan."""
        commitments = self.commitments
        result = await self.run(
            lambda: schedule(
                self.structure, self.criteria, agent=self.agent, commitments=commitments
            )
        )
        self._plan = result.best
        return self._plan


@final
@dataclasses.dataclass(frozen=True, slots=True)
class Exchange:
    """How one request's conversation ended, as the requester saw it.

    Attributes:
        request: The request as first sent.
        agreed: The request both sides committed to (a counter-proposal's window
            when that was taken), or ``None``.
        verdict: The helper's verdict (``None`` if it never answered).
    """

    request: CoordinationRequest
    agreed: CoordinationRequest | None
    verdict: Verdict | None


class HelpRequester(OneShotBehaviour):
    """Asks for every commitment worth having, one Contract Net per request."""

    def __init__(
        self,
        planner: Planner,
        *,
        timeout: float,
        name: str | None = None,
        jointly: bool = False,
    ) -> None:
        """Prepare the requests (computed when the behaviour runs).

        Args:
            planner: The requester's planning state.
            timeout: Seconds (container clock) the helper has for each answer.
            name: For logs.
            jointly: Passed to :func:`~scheduler.coordination_requests` (ask for
                methods needed together, such as two enables of one method).
        """
        super().__init__(name=name)
        self.planner = planner
        self.timeout = timeout
        self.jointly = jointly
        self.exchanges: list[Exchange] = []

    async def run(self) -> None:
        """Compute the requests, negotiate each, commit and re-plan on agreement."""
        planner = self.planner
        existing = planner.commitments
        requests = await planner.run(
            lambda: coordination_requests(
                planner.structure,
                planner.criteria,
                agent=planner.agent,
                commitments=existing,
                jointly=self.jointly,
            )
        )
        for request in requests:
            await self.ready(request.to_agent)
            self.exchanges.append(await self._negotiate(request))

    async def ready(self, helper: str) -> None:
        """Wait until ``helper`` can be asked (override; the default does not wait)."""

    async def _negotiate(self, request: CoordinationRequest) -> Exchange:
        verdicts: list[Verdict] = []
        agreed: list[CoordinationRequest] = []

        async def decide(round: Round) -> Decision:
            verdicts.extend(Verdict.REJECT for _ in round.refusals)
            for proposal in round.proposals:
                try:
                    offered = decode_request(proposal.content)
                    kind = json.loads(proposal.content or "{}").get("verdict")
                except (ContentError, ValueError) as error:
                    self.agent.log.warning("bad proposal", error=str(error))
                    continue
                if kind == "accept" and _same_window(offered, request):
                    verdicts.append(Verdict.ACCEPT)
                    agreed.append(request)
                    return Accept([proposal], content=encode_request(request))
                verdicts.append(Verdict.COUNTER)
                planner = self.planner
                existing = planner.commitments
                taken = await planner.run(
                    partial(
                        reconsider,
                        planner.structure,
                        planner.criteria,
                        offered,
                        commitments=existing,
                    )
                )
                if taken is not None:
                    agreed.append(taken)
                    return Accept([proposal], content=encode_request(taken))
            return Accept([])

        cfp = ACLMessage(
            P.CFP,
            receivers=(AID(request.to_agent),),
            content=encode_request(request),
            language="json",
            ontology=ONTOLOGY,
        )
        result: ContractNetResult = (
            await ContractNetInitiator(cfp, timeout=self.timeout, decide=decide)
            .start(self.agent)
            .result()
        )
        verdict = verdicts[0] if verdicts else None
        if not agreed or not result.informs:
            return Exchange(request, None, verdict)
        self.planner.rely_on(agreed[0])
        await self.planner.replan()
        return Exchange(request, agreed[0], verdict)


class HelpResponder(ContractNetResponder):
    """Answers coordination requests with the helper's side of the toolkit."""

    def __init__(self, planner: Planner, *, name: str | None = None) -> None:
        """Answer requests for ``planner``'s agent."""
        super().__init__(name=name)
        self.planner = planner
        self.decisions: list[Verdict] = []

    async def handle_cfp(self, cfp: ACLMessage) -> ACLMessage:
        """Decide with :func:`evaluate_request`: PROPOSE (accept or counter) or REFUSE."""
        try:
            request = decode_request(cfp.content)
        except ContentError as error:
            self.agent.log.warning("bad coordination request", error=str(error))
            return cfp.create_reply(P.NOT_UNDERSTOOD, str(error))
        planner = self.planner
        if request.to_agent != planner.agent:
            return cfp.create_reply(
                P.REFUSE, json.dumps({"verdict": "reject", "error": f"not {request.to_agent}"})
            )
        existing = planner.commitments
        try:
            decision = await planner.run(
                lambda: evaluate_request(
                    planner.structure, planner.criteria, request, commitments=existing
                )
            )
        except CollaborationError as error:
            self.agent.log.warning("cannot help", error=str(error))
            return cfp.create_reply(
                P.REFUSE, json.dumps({"verdict": "reject", "error": str(error)})
            )
        self.decisions.append(decision.verdict)
        if decision.verdict is Verdict.ACCEPT:
            content = encode_request(request, verdict="accept", loss=decision.loss)
            return cfp.create_reply(P.PROPOSE, content)
        if decision.verdict is Verdict.COUNTER and decision.proposal is not None:
            content = encode_request(decision.proposal, verdict="counter", loss=decision.loss)
            return cfp.create_reply(P.PROPOSE, content)
        loss = decision.loss if math.isfinite(decision.loss) else -1.0
        return cfp.create_reply(P.REFUSE, json.dumps({"verdict": "reject", "loss": loss}))

    async def handle_accept(self, accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
        """Commit to the agreed request, re-plan, and confirm with INFORM."""
        try:
            agreed = decode_request(accept.content)
        except ContentError as error:
            return accept.create_reply(P.FAILURE, str(error))
        offered = decode_request(proposal.content)
        if not _same_window(agreed, offered) or agreed.task != offered.task:
            return accept.create_reply(P.FAILURE, "accepted window differs from the proposal")
        try:
            self.planner.oblige(agreed)
        except CollaborationError as error:
            return accept.create_reply(P.FAILURE, str(error))
        await self.planner.replan()
        return accept.create_reply(P.INFORM, encode_request(agreed))


def _same_window(a: CoordinationRequest, b: CoordinationRequest) -> bool:
    return a.deadline == b.deadline and a.earliest_start_time == b.earliest_start_time


def _promise(request: CoordinationRequest, structure: Structure) -> Commitment:
    """The requester's side of an agreed request: the helper's quality arrives in the window."""
    quality = structure.index.max_quality(request.task)
    return request.commitment().model_copy(update={"minimum_quality": quality})
