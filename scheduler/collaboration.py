"""The collaboration toolkit: when to ask another agent for help, and whether to grant it.

Pure decision functions over TAEMS structures (``TAEMS.md`` section 7, the paper's
figures 3 and 4); :mod:`scheduler.behaviours` does the messaging.

* The requester (:func:`coordination_requests`) compares its best schedule with
  and without each commitment another agent could make, one nonlocal method at a
  time, and asks for the commitments whose *gain* is positive. The gain function
  is pluggable; :func:`quality_gain`, the default, is ``w_Q · (Q_with − Q_without)``,
  which gives the paper's 2.0 = 0.5 × (11 − 7).
* The helper (:func:`evaluate_request`) re-plans with the requested task as an
  obligation and measures its *loss* with the same kind of function, arguments
  swapped. It accepts iff ``loss < gain`` (a tie rejects); otherwise it
  counter-proposes the earliest later window it can keep at a loss below the gain,
  or rejects.
* The requester re-evaluates a counter-proposal with :func:`reconsider`.

**[agentrt]** choices made here:

* A request's window is the span of the requester's methods that the nonlocal
  method acts on in the best schedule with the commitment: for the paper's joint
  action, the team method's run, 1 to 6. Its deadline is the end of that span,
  its ``earliest_start_time`` the beginning. A nonlocal node inside the tree
  (no method acted on) is asked for by its effective deadline, or by the
  schedule's finish when it has none.
* A counter-proposal keeps the window's length and moves it to start at the end
  of one of the helper's own scheduled methods (the natural gaps in its plan).
* A helper adopts a nonlocal placeholder of the requested task that it owns in
  its structure as its own method; it cannot help with a task it has no method for.
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import final

from scheduler.criteria import Criteria
from scheduler.dtc import DEFAULT_FOCUS, schedule
from scheduler.result import Schedule
from taems.evaluation import Observed
from taems.model import Commitment, CommitmentType, Method, Structure

__all__ = [
    "CollaborationError",
    "CoordinationRequest",
    "Decision",
    "Gain",
    "Verdict",
    "coordination_requests",
    "evaluate_request",
    "quality_gain",
    "reconsider",
]

_EPSILON = 1e-9


class CollaborationError(ValueError):
    """A request the helper cannot even consider (it has no method for the task)."""


@final
@dataclass(frozen=True, slots=True)
class CoordinationRequest:
    """A request for another agent's work (the paper's figure 4).

    Attributes:
        from_agent: Who asks (and gains).
        to_agent: Who is asked to do ``task``.
        task: The method the requester needs from the helper.
        deadline: When the work must be done by.
        gain: The requester's gain from the commitment (its gain function's value).
        earliest_start_time: When the work may start (a joint action's start).

    >>> CoordinationRequest("Police-A", "Police-B", "Help-Remove-Blockage-Team", 6.0, 2.0).gain
    2.0
    """

    from_agent: str
    to_agent: str
    task: str
    deadline: float
    gain: float
    earliest_start_time: float = 0.0

    def commitment(self) -> Commitment:
        """The commitment this request becomes once granted: the helper does ``task``.

        Both sides schedule with it: the helper as an obligation on its method, the
        requester as a promise on its nonlocal placeholder.
        """
        return Commitment(
            label=f"{self.to_agent}:{self.task}@{self.deadline:g}",
            type=CommitmentType.DEADLINE,
            from_agent=self.to_agent,
            to_agent=self.from_agent,
            task=self.task,
            importance=1.0,
            earliest_start_time=self.earliest_start_time,
            deadline=self.deadline,
        )


Gain = Callable[[Schedule | None, Schedule | None, Criteria], float]
"""``gain(with_commitment, without_commitment, criteria)``: local utility difference.

The helper uses the same function as ``gain(without, with, criteria)`` for its loss.
``None`` stands for "no schedule" (utility of doing nothing).
"""


def quality_gain(
    with_commitment: Schedule | None, without_commitment: Schedule | None, criteria: Criteria
) -> float:
    """The default gain: ``w_Q · (Q_with − Q_without)`` (``TAEMS.md`` section 7).

    >>> from scheduler.criteria import Criteria
    >>> quality_gain(None, None, Criteria(quality=0.5, duration=0.4, cost=0.1))
    0.0
    """
    with_q = with_commitment.quality if with_commitment is not None else 0.0
    without_q = without_commitment.quality if without_commitment is not None else 0.0
    return criteria.quality * (with_q - without_q)


class Verdict(enum.Enum):
    """The helper's answer to a request."""

    ACCEPT = enum.auto()
    REJECT = enum.auto()
    COUNTER = enum.auto()


@final
@dataclass(frozen=True, slots=True)
class Decision:
    """What the helper decided, and why.

    Attributes:
        verdict: Accept, reject or counter-propose.
        request: The request decided on.
        loss: The helper's loss at the requested window (``inf`` if it cannot
            keep that window at all).
        proposal: The counter-proposal (``verdict`` is ``COUNTER``), else ``None``.
        schedule: The helper's best schedule with the commitment it would make
            (the request's or the proposal's); ``None`` when it rejects.
    """

    verdict: Verdict
    request: CoordinationRequest
    loss: float
    proposal: CoordinationRequest | None = None
    schedule: Schedule | None = None


def coordination_requests(
    structure: Structure,
    criteria: Criteria,
    *,
    agent: str,
    gain: Gain = quality_gain,
    commitments: Sequence[Commitment] = (),
    now: float = 0.0,
    executed: Mapping[str, Observed] | None = None,
    focus: int = DEFAULT_FOCUS,
    jointly: bool = False,
) -> list[CoordinationRequest]:
    """The requests ``agent`` should send, one per nonlocal method worth asking for.

    Args:
        structure: The requester's structure, with nonlocal placeholders for
            other agents' methods.
        criteria: The requester's criteria.
        agent: The requester.
        gain: The gain function (default :func:`quality_gain`).
        commitments: Commitments already in force (methods they cover are not
            asked for again).
        now: Planning time.
        executed: Methods already run (replanning).
        focus: Passed to :func:`scheduler.schedule`.
        jointly: Weigh each nonlocal method as if the other nonlocal methods not
            yet covered were promised too (what-if commitments), so that methods
            needed together (two enables of one method, the paper's figure 2) are
            each worth asking for; **[agentrt]** each gain is then that method's
            marginal value given the others. False weighs each one alone.

    Returns:
        Requests with positive gain, in the structure's order of the nonlocal methods.
    """
    every = (*structure.commitments, *commitments)
    covered = {c.task for c in every}
    plan = _Planner(structure, criteria, agent, now, executed, focus)
    without = plan.best(commitments)
    requests: list[CoordinationRequest] = []
    index = structure.index
    wanted = [
        node
        for node in structure.nodes
        if isinstance(node, Method)
        and node.is_nonlocal
        and node.agent
        and node.agent != agent
        and node.label not in covered
    ]
    what_ifs = {
        node.label: Commitment(
            label=f"what-if:{node.label}",
            type=CommitmentType.DEADLINE,
            from_agent=node.agent,
            to_agent=agent,
            task=node.label,
            importance=-1.0,
            minimum_quality=index.max_quality(node.label),
        )
        for node in wanted
    }
    for node in wanted:
        owner = node.agent
        others = tuple(c for label, c in what_ifs.items() if jointly and label != node.label)
        base = (*commitments, *others)
        if jointly:
            without = plan.best(base)
        hoped = plan.best((*base, what_ifs[node.label]))
        if hoped is None:
            continue
        est, deadline = _window(structure, node.label, hoped, now)
        draft = CoordinationRequest(agent, owner, node.label, deadline, 0.0, est)
        firm = plan.best((*base, _promise(draft, index.max_quality(node.label))))
        value = gain(firm, without, criteria)
        if value > _EPSILON:
            requests.append(dataclasses.replace(draft, gain=value))
    return requests


def evaluate_request(
    structure: Structure,
    criteria: Criteria,
    request: CoordinationRequest,
    *,
    loss: Gain = quality_gain,
    commitments: Sequence[Commitment] = (),
    now: float = 0.0,
    executed: Mapping[str, Observed] | None = None,
    counter: bool = True,
    focus: int = DEFAULT_FOCUS,
) -> Decision:
    """Decide on ``request`` as its helper, ``request.to_agent``.

    Args:
        structure: The helper's structure; it must have a method for
            ``request.task`` (its own, or a nonlocal placeholder it owns).
        criteria: The helper's criteria.
        request: The request.
        loss: The utility function, called as ``loss(without, with, criteria)``.
        commitments: Commitments the helper already has.
        now: Planning time.
        executed: Methods already run (replanning).
        counter: Whether to look for a counter-proposal before rejecting.
        focus: Passed to :func:`scheduler.schedule`.

    Returns:
        ``ACCEPT`` iff the loss is below the gain; else ``COUNTER`` with the earliest
        later window whose loss is below the gain, or ``REJECT``.

    Raises:
        CollaborationError: the helper has no method for the task.
    """
    agent = request.to_agent
    own = adopt(structure, request.task, agent)
    plan = _Planner(own, criteria, agent, now, executed, focus)
    without = plan.best(commitments)

    def cost_of(proposal: CoordinationRequest) -> tuple[float, Schedule | None]:
        obligation = proposal.commitment()
        kept = plan.best((*commitments, obligation))
        if kept is None or request.task not in kept.methods:
            return math.inf, None
        return loss(without, kept, criteria), kept

    lost, kept = cost_of(request)
    if lost < request.gain:
        return Decision(Verdict.ACCEPT, request, lost, schedule=kept)
    if counter:
        length = request.deadline - request.earliest_start_time
        gaps = sorted({e.finish for e in without.elements} if without is not None else set())
        for start in gaps:
            if start <= request.earliest_start_time + _EPSILON:
                continue
            proposal = dataclasses.replace(
                request, earliest_start_time=start, deadline=start + length
            )
            later, kept_later = cost_of(proposal)
            if later < request.gain:
                return Decision(Verdict.COUNTER, request, lost, proposal, kept_later)
    return Decision(Verdict.REJECT, request, lost)


def reconsider(
    structure: Structure,
    criteria: Criteria,
    proposal: CoordinationRequest,
    *,
    gain: Gain = quality_gain,
    commitments: Sequence[Commitment] = (),
    now: float = 0.0,
    executed: Mapping[str, Observed] | None = None,
    focus: int = DEFAULT_FOCUS,
) -> CoordinationRequest | None:
    """The requester's second look at a counter-proposal.

    Returns:
        The proposal with the gain it really brings the requester at its new
        window, if that gain is positive; ``None`` if it is not worth taking.
    """
    agent = proposal.from_agent
    plan = _Planner(structure, criteria, agent, now, executed, focus)
    without = plan.best(commitments)
    quality = structure.index.max_quality(proposal.task)
    value = gain(plan.best((*commitments, _promise(proposal, quality))), without, criteria)
    if value <= _EPSILON:
        return None
    return dataclasses.replace(proposal, gain=value)


def adopt(structure: Structure, task: str, agent: str) -> Structure:
    """``structure`` with ``task`` as ``agent``'s own method (a placeholder made real).

    Raises:
        CollaborationError: ``task`` is not a method of ``structure``, or it is
            another agent's.
    """
    node = structure.index.methods.get(task)
    if node is None:
        raise CollaborationError(f"agent {agent!r} has no method {task!r} to help with")
    if node.agent not in ("", agent):
        raise CollaborationError(
            f"method {task!r} belongs to agent {node.agent!r}, not to {agent!r}"
        )
    if not node.is_nonlocal:
        return structure
    real = node.model_copy(update={"is_nonlocal": False, "agent": agent})
    nodes = tuple(real if n.label == task else n for n in structure.nodes)
    fields = {name: getattr(structure, name) for name in type(structure).model_fields}
    fields["nodes"] = nodes
    return Structure(**fields)


class _Planner:
    """The requester's or helper's scheduler with everything but commitments fixed."""

    def __init__(
        self,
        structure: Structure,
        criteria: Criteria,
        agent: str,
        now: float,
        executed: Mapping[str, Observed] | None,
        focus: int,
    ) -> None:
        self.structure = structure
        self.criteria = criteria
        self.agent = agent
        self.now = now
        self.executed = executed
        self.focus = focus

    def best(self, commitments: Sequence[Commitment]) -> Schedule | None:
        return schedule(
            self.structure,
            self.criteria,
            agent=self.agent,
            commitments=commitments,
            now=self.now,
            executed=self.executed,
            focus=self.focus,
        ).best


def _promise(request: CoordinationRequest, quality: float) -> Commitment:
    """The requester's view of a granted request: the helper's quality arrives in the window."""
    return request.commitment().model_copy(update={"minimum_quality": quality})


def _window(structure: Structure, task: str, hoped: Schedule, now: float) -> tuple[float, float]:
    """(est, deadline) to ask for: the span of the methods ``task`` acts on in ``hoped``."""
    index = structure.index
    targets: set[str] = set()
    stack = [nle.target for nle in index.out_of.get(task, ())]
    while stack:
        label = stack.pop()
        node = index.nodes.get(label)
        if isinstance(node, Method):
            targets.add(label)
        elif node is not None:
            stack.extend(node.subtasks)
    span = [e for e in hoped.elements if e.method in targets]
    if span:
        return min(e.start for e in span), max(e.finish for e in span)
    _, deadline = index.window(task)
    return now, deadline if math.isfinite(deadline) else hoped.finish_time
