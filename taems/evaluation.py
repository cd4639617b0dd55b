"""Evaluate a schedule against a structure: the single source of truth for Q, C and D.

:func:`evaluate` takes a structure and ``(method label, start time)`` pairs (for
one agent or several: a method's owner is its ``agent``), plus optional
commitments and already-executed methods with observed outcomes, and computes
``../shared/TAEMS.md`` sections 2 to 4. It is a pure function and is written for
the scheduler, which calls it many times per run (target: a 10,000-method
schedule in under a second, see ``benchmarks/taems.py``).

The choices the sources leave open, made here **[agentrt]**:

* **Timeline.** Each agent runs its methods one at a time in order of scheduled
  start. A method actually starts at the latest of its scheduled start, its
  effective earliest start (EST and arrival times of it and its ancestors) and the
  finish of the agent's previous method; start and finish are distributions
  (an exact Markov chain per agent, since durations are independent).
* **Independence.** Distributions of different methods are independent; node
  qualities combine children's distributions by joint sum/max/min as if
  independent, and cross-agent times are compared as independent variables.
* **NLE activation** follows the source's quality over time and is judged at the
  target's start (``../shared/TAEMS.md`` section 3): an NLE is active with the
  probability that the source, as it stands at the target's start minus the
  ``delay``, has quality > 0, so it turns off again when that quality has returned
  to 0 (a ``q_exactly_one`` task once a second child has quality, a ``q_last``
  task once a child with quality 0 finished last, or anything above such a task).
  Only methods that have finished by then count, each with the probability that it
  has (a method's own quality never drops: it is 0 until it finishes); a task's
  quality by then is its QAF over that state, so ``q_min``, ``q_sum_all`` and
  ``q_seq_*`` sources count only once every child finished. Methods are evaluated
  in order of expected actual start (each agent's own in scheduled order), so a
  source expected to start after the target is treated as not yet done, and one
  expected to start earlier is seen even if it was scheduled after the target. A
  method earlier in the same agent's sequence with no delay has always finished by
  then. enables/disables then mix the target's quality with 0; the
  facilitates/hinders ratio is ``r = E[Q_source by then] / Qmax(source)`` and the
  powers are used by their expected values.
* **Nonlocal sources** have no timeline here: a commitment on the source
  (``deadline``, ``do``, ``est_and_dl_and_do``) activates the NLE when its result
  is due by the target's expected start, or when it covers the target's whole
  execution (commitment EST <= target start and deadline >= target finish, the
  joint action of the paper's figure 3). Without such a commitment it is inactive.
* **Nonlocal nodes inside a tree** earn the commitment's ``minimum_quality`` if a
  commitment on them is due by the node's effective deadline, else nothing.
* **Deadlines**: quality of a method finishing after its effective deadline is 0
  (per outcome, by the probability of finishing late).
* **Resources** are judged on the expected timeline: limits apply when the level
  is out of bounds at the method's expected start or at any point up to its
  expected finish, so a limits is inactive again once the level is back within
  bounds (a non-consumable resource given back, a consumable one replenished). To
  know who overlaps whom, the schedule is evaluated once without limits to get
  expected times, then again with them. A
  ``per_time_unit`` amount flows evenly while the method runs; a
  ``duration_independent`` amount is taken (or given) whole at its start. A
  non-consumable resource gets the amount back when the method ends.
* **QAF timing** (``q_last``, ``q_seq_*``) uses expected start and finish times;
  a task's start is its earliest child start and its finish its latest child
  finish. A task child counts as finished when any method below it finished.
  Children are independent, so when a child may or may not have finished (judged at
  a target's start) ``q_sum_all`` and ``q_seq_*`` hold with the probability that
  all did, and ``q_last`` takes each child with the probability that it finished and
  no child expected to finish after it did.
* **Schedule duration** is the latest finish over all agents minus the earliest
  scheduled start; **quality** is the sum of the task groups' qualities (or the
  quality of ``root`` when given); **cost** is the sum over executed methods.
"""

from __future__ import annotations

import heapq
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import final

from taems._exceptions import EvaluationError
from taems.distribution import Distribution
from taems.model import (
    Commitment,
    CommitmentType,
    Interrelationship,
    Method,
    NleKind,
    Qaf,
    ResourceModel,
    Structure,
    StructureIndex,
    Task,
)

__all__ = ["Evaluation", "MethodResult", "Observed", "evaluate"]

_ZERO = Distribution.point(0.0)
_EPSILON = 1e-9
_DELIVERING = (CommitmentType.DEADLINE, CommitmentType.DO, CommitmentType.EST_AND_DL_AND_DO)
_SEQUENTIAL = (Qaf.Q_SEQ_MIN, Qaf.Q_SEQ_MAX, Qaf.Q_SEQ_SUM, Qaf.Q_SEQ_LAST)


@final
@dataclass(frozen=True, slots=True)
class Observed:
    """A method that has already run, with what actually happened.

    Attributes:
        start: When it started.
        quality: The quality it achieved.
        cost: What it cost.
        duration: How long it took.
    """

    start: float
    quality: float
    cost: float
    duration: float


@final
@dataclass(frozen=True, slots=True)
class MethodResult:
    """One method's actual outcome in a schedule, after NLEs, resources, EST and deadlines.

    Attributes:
        label: The method.
        agent: Who runs it.
        scheduled_start: The start the schedule asked for (the observed start if it ran).
        start: Distribution of the actual start.
        finish: Distribution of the finish.
        quality: Distribution of the quality it earns.
        cost: Distribution of its cost.
        duration: Distribution of its duration.
        enabled: Probability that no hard NLE (enables/disables) zeroed its quality.
        on_time: Probability that it finishes by its effective deadline.
        active: Labels of the NLEs with a non-zero effect on it.
        observed: Whether it had already run (its values are then certain).
        outcome_quality: ``(outcome label, density, quality)`` per outcome, after
            effects; what an NLE with ``from_outcome`` looks at. For an observed
            method every outcome carries the observed quality (which outcome
            happened is not recorded).
    """

    label: str
    agent: str
    scheduled_start: float
    start: Distribution
    finish: Distribution
    quality: Distribution
    cost: Distribution
    duration: Distribution
    enabled: float = 1.0
    on_time: float = 1.0
    active: tuple[str, ...] = ()
    observed: bool = False
    outcome_quality: tuple[tuple[str, float, Distribution], ...] = field(default=(), repr=False)

    @property
    def expected_start(self) -> float:
        """Expected actual start."""
        return self.start.expected

    @property
    def expected_finish(self) -> float:
        """Expected finish."""
        return self.finish.expected


@final
@dataclass(frozen=True, slots=True)
class Evaluation:
    """The result of :func:`evaluate`.

    Both mappings are read-only views: an evaluation is a value.

    Attributes:
        methods: Each scheduled or executed method's result, in order of expected
            actual start (each agent's in its scheduled order).
        node_quality: Quality distribution of every node of the structure (0 when
            nothing below it ran).
        quality: The schedule's quality distribution.
        cost: The schedule's cost distribution.
        duration: The schedule's duration distribution (makespan).
        finish: Distribution of the time the last method finishes.
        start: The earliest scheduled start (the schedule's origin).
    """

    methods: Mapping[str, MethodResult]
    node_quality: Mapping[str, Distribution]
    quality: Distribution
    cost: Distribution
    duration: Distribution
    finish: Distribution
    start: float

    @property
    def expected_quality(self) -> float:
        """E[quality] of the schedule."""
        return self.quality.expected

    @property
    def expected_cost(self) -> float:
        """E[cost] of the schedule."""
        return self.cost.expected

    @property
    def expected_duration(self) -> float:
        """E[duration] of the schedule."""
        return self.duration.expected

    @property
    def expected_finish(self) -> float:
        """E[finish time] of the schedule."""
        return self.finish.expected


def evaluate(
    structure: Structure,
    schedule: Iterable[tuple[str, float]],
    *,
    commitments: Sequence[Commitment] = (),
    executed: Mapping[str, Observed] | None = None,
    root: str | None = None,
) -> Evaluation:
    """Evaluate ``schedule`` on ``structure`` (see the module docstring for the rules).

    Args:
        structure: A validated structure.
        schedule: ``(method label, start time)`` pairs, any agents, any order.
        commitments: Commitments in force besides the structure's own.
        executed: Methods that already ran, by label, with observed outcomes; they
            need not appear in ``schedule`` and are taken as certain.
        root: Node whose quality is the schedule's quality; all task groups
            (summed) when not given.

    Returns:
        Per-method outcomes, per-node qualities and the schedule's Q/C/D.

    Raises:
        EvaluationError: a label is not a method of the structure, is a nonlocal
            placeholder, or appears twice; or the subtask graph has an unknown
            child or a cycle (possible only for a structure never validated).
    """
    index = structure.index
    problem = index.graph_problem()
    if problem is not None:
        raise EvaluationError(f"cannot evaluate: {problem}")
    done = dict(executed) if executed is not None else {}
    entries: list[tuple[float, int, str]] = []
    seen: set[str] = set()
    for order, (label, start) in enumerate(schedule):
        method = index.methods.get(label)
        if method is None:
            raise EvaluationError(f"schedule entry {order}: {label!r} is not a method")
        if method.is_nonlocal:
            raise EvaluationError(f"schedule entry {order}: {label!r} is a nonlocal placeholder")
        if label in seen:
            raise EvaluationError(f"schedule entry {order}: {label!r} is scheduled twice")
        seen.add(label)
        observed = done.get(label)
        entries.append((observed.start if observed else float(start), order, label))
    for label, observed in done.items():
        if label not in index.methods:
            raise EvaluationError(f"executed method {label!r} is not a method")
        if label not in seen:
            entries.append((observed.start, len(entries), label))
    entries.sort()
    promises = tuple(structure.commitments) + tuple(commitments)
    by_task: dict[str, list[Commitment]] = {}
    for commitment in promises:
        by_task.setdefault(commitment.task, []).append(commitment)

    levels: _ResourceLevels | None = None
    if index.has_limits:
        first = _Run(index, by_task, done, None).run(entries)
        levels = _ResourceLevels(structure, first)
    run = _Run(index, by_task, done, levels)
    run.run(entries)
    return _summarise(index, run, by_task, entries, root)


class _Run:
    """One pass over the schedule in start order, building each method's result."""

    def __init__(
        self,
        index: StructureIndex,
        promises: Mapping[str, list[Commitment]],
        done: Mapping[str, Observed],
        levels: _ResourceLevels | None,
    ) -> None:
        self.index = index
        self.promises = promises
        self.done = done
        self.levels = levels
        self.results: dict[str, MethodResult] = {}
        # Nodes with a method that ran at or below them; the rest have quality 0.
        self.touched: set[str] = set()

    def run(self, entries: list[tuple[float, int, str]]) -> dict[str, MethodResult]:
        """Evaluate every method in order of expected actual start; each agent is a chain.

        [agentrt] Each agent runs its entries in (scheduled start, input order) order.
        Across agents the next method evaluated is the one whose actual start is
        expected soonest (ties: scheduled start, then input order), so every method
        expected to start before a target has its result when the target's NLEs are
        judged, even when the target starts later than scheduled.
        """
        chains: dict[str, list[tuple[float, int, str]]] = {}
        for entry in entries:
            chains.setdefault(self.index.methods[entry[2]].agent, []).append(entry)
        ready: list[tuple[float, float, int, str, int, Distribution]] = []
        for agent, chain in chains.items():
            self._push(ready, agent, chain, 0, None)
        while ready:
            _, planned, _, agent, position, start = heapq.heappop(ready)
            chain = chains[agent]
            label = chain[position][2]
            method = self.index.methods[label]
            observed = self.done.get(label)
            if observed is not None:
                result = _observed_result(method, observed)
            else:
                result = self._method(method, planned, start)
            self.results[label] = result
            self.index.mark_ancestors(label, self.touched)
            self._push(ready, agent, chain, position + 1, result.finish)
        return self.results

    def _push(
        self,
        ready: list[tuple[float, float, int, str, int, Distribution]],
        agent: str,
        chain: list[tuple[float, int, str]],
        position: int,
        after: Distribution | None,
    ) -> None:
        """Queue the agent's method at ``position`` with its actual start distribution."""
        if position >= len(chain):
            return
        planned, order, label = chain[position]
        observed = self.done.get(label)
        if observed is not None:
            start = Distribution.point(observed.start)
        else:
            est, _ = self.index.window(label)
            floor = max(planned, est)
            start = after.at_least(floor) if after is not None else Distribution.point(floor)
        heapq.heappush(ready, (start.expected, planned, order, agent, position, start))

    def _method(self, method: Method, planned: float, start: Distribution) -> MethodResult:
        _, deadline = self.index.window(method.label)
        gate = 1.0
        q_factor = d_factor = c_factor = 1.0
        active: list[str] = []
        nominal_finish = start.expected + method.duration.expected
        for nle in self.index.into.get(method.label, ()):
            kind = nle.kind
            if kind is NleKind.ENABLES or kind is NleKind.DISABLES:
                p = self._activation(nle, method, start, nominal_finish)
                if p > 0.0:
                    active.append(nle.label)
                gate *= p if kind is NleKind.ENABLES else 1.0 - p
            elif kind is NleKind.FACILITATES or kind is NleKind.HINDERS:
                # [agentrt] Decker's form: r = Q(source at start) / Qmax(source).
                r = self._ratio(nle, method, start, nominal_finish)
                if r <= 0.0:
                    continue
                active.append(nle.label)
                qp, dp, cp = _powers(nle)
                if kind is NleKind.FACILITATES:
                    q_factor *= 1.0 + qp * r
                    d_factor *= max(0.0, 1.0 - dp * r)
                    c_factor *= max(0.0, 1.0 - cp * r)
                else:
                    q_factor *= max(0.0, 1.0 - qp * r)
                    d_factor *= 1.0 + dp * r
                    c_factor *= 1.0 + cp * r
            elif kind is NleKind.LIMITS and self.levels is not None:
                # [agentrt] out of bounds at the start or at any point while it runs.
                if self.levels.out_of_bounds(nle.source, method.label):
                    active.append(nle.label)
                    qp, dp, cp = _powers(nle)
                    q_factor *= max(0.0, 1.0 - qp)
                    d_factor *= 1.0 + dp
                    c_factor *= 1.0 + cp
        outcomes = method.outcomes
        bounded = deadline != float("inf")
        if gate == 1.0 and q_factor == d_factor == c_factor == 1.0 and not bounded:
            # Nothing changes the method: its marginals are cached on the model.
            duration = method.duration
            return MethodResult(
                label=method.label,
                agent=method.agent,
                scheduled_start=planned,
                start=start,
                finish=start + duration,
                quality=method.quality,
                cost=method.cost,
                duration=duration,
                active=tuple(active),
                outcome_quality=tuple((o.label, o.density, o.quality) for o in outcomes),
            )
        per_outcome: list[tuple[str, float, Distribution]] = []
        qualities: list[tuple[float, Distribution]] = []
        on_time = 0.0
        for outcome in outcomes:
            q = outcome.quality.scale(q_factor)
            p_time = 1.0
            if bounded:  # [agentrt] finishing after the effective deadline earns 0
                p_time = (start + outcome.duration.scale(d_factor)).probability_at_most(
                    deadline + _EPSILON
                )
            on_time += outcome.density * p_time
            keep = gate * p_time
            if keep < 1.0:
                q = q.or_zero(keep)
            per_outcome.append((outcome.label, outcome.density, q))
            qualities.append((outcome.density, q))
        if len(outcomes) == 1:
            quality = qualities[0][1]
            duration = outcomes[0].duration.scale(d_factor)
            cost = outcomes[0].cost.scale(c_factor)
        else:
            quality = Distribution.mixture(qualities)
            duration = method.duration.scale(d_factor)
            cost = method.cost.scale(c_factor)
        return MethodResult(
            label=method.label,
            agent=method.agent,
            scheduled_start=planned,
            start=start,
            finish=start + duration,
            quality=quality,
            cost=cost,
            duration=duration,
            enabled=gate,
            on_time=on_time,
            active=tuple(active),
            outcome_quality=tuple(per_outcome),
        )

    # -- NLE sources -------------------------------------------------------------------

    def _covered(self, source: str, start: Distribution, finish: float) -> bool:
        """Whether a commitment on a nonlocal source delivers for a target run.

        [agentrt] Either the result is due by the target's start, or the commitment
        covers the whole run (the paper's joint action: deadline >= target finish).
        """
        begin = start.expected
        for commitment in self.promises.get(source, ()):
            if commitment.type not in _DELIVERING:
                continue
            due = commitment.deadline if commitment.deadline is not None else float("inf")
            opens = commitment.earliest_start_time or 0.0
            if due <= begin + _EPSILON:
                return True
            if opens <= begin + _EPSILON and due + _EPSILON >= finish:
                return True
        return False

    def _activation(
        self, nle: Interrelationship, target: Method, start: Distribution, finish: float
    ) -> float:
        source = self.index.nodes[nle.source]
        if source.is_nonlocal:
            return 1.0 if self._covered(source.label, start, finish) else 0.0
        return self._snapshot(nle.source, nle, target, start).unconditional.probability_positive()

    def _ratio(
        self, nle: Interrelationship, target: Method, start: Distribution, finish: float
    ) -> float:
        source = self.index.nodes[nle.source]
        if source.is_nonlocal:
            return 1.0 if self._covered(source.label, start, finish) else 0.0
        best = self.index.max_quality(nle.source)
        if best <= 0.0:
            return 0.0
        snapshot = self._snapshot(nle.source, nle, target, start)
        return min(1.0, snapshot.unconditional.expected / best)

    def _snapshot(
        self, label: str, nle: Interrelationship, target: Method, start: Distribution
    ) -> _Child:
        """The state of ``label`` as the target sees it at ``start``, after ``delay``.

        [agentrt] The NLE sees the source as it is at the target's start minus the
        delay: only the methods below it that have finished by then count (each with
        the probability that it has), and a task's quality is its QAF over that
        state, so a source whose quality has returned to 0 by then (``q_exactly_one``
        once a second child has quality, ``q_last`` once a child with quality 0
        finished last) leaves the NLE inactive, and a source whose QAF needs every
        child (``q_min``, ``q_sum_all``, ``q_seq_*``) activates it only once they
        all have finished.
        """
        if label not in self.touched:
            return _NOTHING
        node = self.index.nodes[label]
        if isinstance(node, Method):
            result = self.results.get(label)
            if result is None or label == target.label:
                return _NOTHING
            p_time = self._finished_by(result, nle, target, start)
            if p_time <= 0.0:
                return _NOTHING
            quality = result.quality
            if nle.source_outcome is not None and label == nle.source:
                parts = [
                    (density, q)
                    for name, density, q in result.outcome_quality
                    if name == nle.source_outcome
                ]
                weight = sum(d for d, _ in parts)
                if weight <= 0.0:
                    return _NOTHING
                quality = Distribution.mixture((d / weight, q) for d, q in parts).or_zero(weight)
            return _Child(quality, p_time, result.expected_start, result.expected_finish)
        children = []
        none_done = 1.0
        begin, end = float("inf"), float("-inf")
        for child in node.subtasks:
            state = self._snapshot(child, nle, target, start)
            if state.done > 0.0:
                none_done *= 1.0 - state.done
                begin = min(begin, state.start)
                end = max(end, state.finish)
                weight = self.index.nodes[child].weighting_factor
                if weight != 1.0:
                    state = _Child(
                        state.quality.scale(weight), state.done, state.start, state.finish
                    )
            children.append(state)
        done = 1.0 - none_done
        if done <= 0.0:
            return _NOTHING
        return _Child(_given(_accumulate(node.qaf, children), done), done, begin, end)

    def _finished_by(
        self, result: MethodResult, nle: Interrelationship, target: Method, start: Distribution
    ) -> float:
        same_chain = result.agent == target.agent and nle.delay.max == 0.0
        if same_chain:
            return 1.0
        return _probability_le(result.finish + nle.delay, start)


@final
@dataclass(frozen=True, slots=True)
class _Child:
    """What a QAF needs to know about one child.

    Attributes:
        quality: The child's quality given that it counts as finished.
        done: Probability that it counts as finished (a method: it finished; a task:
            a method below it finished). In a finished schedule 1.0 or 0.0; judged at
            a target's start, the chance of having finished by then.
        start: Expected start of what counts (the earliest finished method below it).
        finish: Expected finish of what counts (the latest finished method below it).
    """

    quality: Distribution
    done: float
    start: float
    finish: float

    @property
    def unconditional(self) -> Distribution:
        """The quality, 0 when not finished."""
        return self.quality.or_zero(self.done)


_NOTHING = _Child(_ZERO, 0.0, 0.0, 0.0)


def _span(
    index: StructureIndex,
    results: Mapping[str, MethodResult],
    touched: set[str],
    label: str,
) -> tuple[bool, float, float]:
    """(executed, expected start, expected finish) of a node from the methods that ran."""
    if label not in touched:
        return False, 0.0, 0.0
    node = index.nodes[label]
    if isinstance(node, Method):
        result = results.get(label)
        if result is None:
            return False, 0.0, 0.0
        return True, result.expected_start, result.expected_finish
    executed = False
    start, finish = float("inf"), float("-inf")
    for child in node.subtasks:
        ran, child_start, child_finish = _span(index, results, touched, child)
        if ran:
            executed = True
            start = min(start, child_start)
            finish = max(finish, child_finish)
    return (executed, start, finish) if executed else (False, 0.0, 0.0)


def _accumulate(qaf: Qaf, children: Sequence[_Child]) -> Distribution:
    """Apply a QAF to children in listed order (``../shared/TAEMS.md`` section 2).

    Children are independent; a child that has not finished has quality 0. The
    result is the task's quality, 0 where no child finished.
    """
    if not children:
        return _ZERO
    if qaf in (Qaf.Q_SUM_ALL, *_SEQUENTIAL):
        every = 1.0
        for child in children:
            every *= child.done
        if every <= 0.0:
            return _ZERO
        if qaf in _SEQUENTIAL:
            for before, after in zip(children, children[1:], strict=False):
                if after.start + _EPSILON < before.finish:
                    return _ZERO
        if qaf is Qaf.Q_SEQ_MIN:
            result = children[0].quality
            for child in children[1:]:
                result = result.minimum(child.quality)
        elif qaf is Qaf.Q_SEQ_MAX:
            result = children[0].quality
            for child in children[1:]:
                result = result.maximum(child.quality)
        elif qaf is Qaf.Q_SEQ_LAST:
            result = _last(children)
        else:
            result = _ZERO
            for child in children:
                result = result + child.quality
        return result.or_zero(every)
    if qaf is Qaf.Q_MIN:
        result = children[0].unconditional
        for child in children[1:]:
            result = result.minimum(child.unconditional)
        return result
    if qaf is Qaf.Q_MAX:
        result = children[0].unconditional
        for child in children[1:]:
            result = result.maximum(child.unconditional)
        return result
    if qaf is Qaf.Q_SUM:
        result = _ZERO
        for child in children:
            if child.done > 0.0:
                result = result + child.unconditional
        return result
    if qaf is Qaf.Q_LAST:
        return _last(children)
    return _exactly_one(children)


def _last(children: Sequence[_Child]) -> Distribution:
    """Quality of the child that finished last (ties: the later listed), 0 if none did.

    A child that may not have finished leaves the place to the one that finished
    before it: each child is last with the probability that it finished and no
    child expected to finish after it did.
    """
    ran = sorted((c for c in children if c.done > 0.0), key=lambda c: c.finish)
    if not ran:
        return _ZERO
    if ran[-1].done >= 1.0:
        return ran[-1].quality
    components: list[tuple[float, Distribution]] = []
    later_missing = 1.0
    for child in reversed(ran):
        components.append((later_missing * child.done, child.quality))
        later_missing *= 1.0 - child.done
        if later_missing <= 0.0:
            break
    if later_missing > 0.0:
        components.append((later_missing, _ZERO))
    return Distribution.mixture(components)


def _given(quality: Distribution, done: float) -> Distribution:
    """``quality`` conditioned on the node having finished (inverse of ``or_zero``).

    ``quality`` is 0 with probability at least ``1 - done`` (nothing finished, no
    quality); that mass is taken off the value 0 and the rest renormalised.
    """
    if done >= 1.0:
        return quality
    mass = dict(quality.pairs)
    mass[0.0] = max(0.0, mass.get(0.0, 0.0) - (1.0 - done))
    total = sum(mass.values())
    if total <= 0.0:
        return _ZERO
    return Distribution((v, p / total) for v, p in mass.items())


def _exactly_one(children: Sequence[_Child]) -> Distribution:
    """q_exactly_one: the one child with quality > 0, else 0 (children independent)."""
    qualities = [c.unconditional for c in children]
    positive = [q.probability_positive() for q in qualities]
    components: list[tuple[float, Distribution]] = []
    for i in range(len(children)):
        if positive[i] <= 0.0:
            continue
        others = 1.0
        for j, p in enumerate(positive):
            if j != i:
                others *= 1.0 - p
        weight = positive[i] * others
        if weight <= 0.0:
            continue
        conditional = Distribution((v, p / positive[i]) for v, p in qualities[i] if v > 0.0)
        components.append((weight, conditional))
    rest = 1.0 - sum(w for w, _ in components)
    if rest > 0.0:
        components.append((rest, _ZERO))
    if not components:
        return _ZERO
    total = sum(w for w, _ in components)
    return Distribution.mixture((w / total, d) for w, d in components)


def _probability_le(first: Distribution, second: Distribution) -> float:
    """``P(X <= Y)`` for independent X, Y."""
    if second.is_point:
        return first.probability_at_most(second.values[0] + _EPSILON)
    return sum(p * first.probability_at_most(v + _EPSILON) for v, p in second)


def _powers(nle: Interrelationship) -> tuple[float, float, float]:
    """Expected quality, duration and cost powers (0 when absent)."""
    return (
        nle.quality_power.expected if nle.quality_power is not None else 0.0,
        nle.duration_power.expected if nle.duration_power is not None else 0.0,
        nle.cost_power.expected if nle.cost_power is not None else 0.0,
    )


def _observed_result(method: Method, observed: Observed) -> MethodResult:
    return MethodResult(
        label=method.label,
        agent=method.agent,
        scheduled_start=observed.start,
        start=Distribution.point(observed.start),
        finish=Distribution.point(observed.start + observed.duration),
        quality=Distribution.point(observed.quality),
        cost=Distribution.point(observed.cost),
        duration=Distribution.point(observed.duration),
        observed=True,
        outcome_quality=tuple(
            (o.label, o.density, Distribution.point(observed.quality)) for o in method.outcomes
        ),
    )


class _ResourceLevels:
    """Resource levels over the expected timeline of a first pass."""

    def __init__(self, structure: Structure, results: Mapping[str, MethodResult]) -> None:
        self.resources = structure.index.resources
        self.results = results
        # resource -> (start, finish, signed amount, per time unit?)
        self.flows: dict[str, list[tuple[float, float, float, bool]]] = {}
        for nle in structure.interrelationships:
            if nle.kind not in (NleKind.CONSUMES, NleKind.PRODUCES):
                continue
            result = results.get(nle.source)
            if result is None or nle.amount is None:
                continue
            sign = -1.0 if nle.kind is NleKind.CONSUMES else 1.0
            self.flows.setdefault(nle.target, []).append(
                (
                    result.expected_start,
                    result.expected_finish,
                    sign * nle.amount.expected,
                    nle.model is ResourceModel.PER_TIME_UNIT,
                )
            )

    def level(self, label: str, time: float) -> float:
        """The resource's expected level at ``time`` (changes at ``time`` included)."""
        resource = self.resources[label]
        level = resource.state
        for start, finish, amount, per_unit in self.flows.get(label, ()):
            if time + _EPSILON < start:
                continue
            if not resource.consumable:
                if time < finish - _EPSILON or start == finish == time:
                    level += amount
                continue
            if per_unit:
                level += amount * (min(time, finish) - start)
            else:
                level += amount
        return level

    def out_of_bounds(self, resource_label: str, method_label: str) -> bool:
        """Whether the resource leaves its bounds while the method runs."""
        resource = self.resources.get(resource_label)
        result = self.results.get(method_label)
        if resource is None or result is None:
            return False
        begin, end = result.expected_start, result.expected_finish
        times = {begin, end}
        for start, finish, _, _ in self.flows.get(resource_label, ()):
            times.update(t for t in (start, finish) if begin <= t <= end)
        for time in times:
            level = self.level(resource_label, time)
            if level < resource.depleted_at - _EPSILON or level > resource.overloaded_at + _EPSILON:
                return True
        return False


def _summarise(
    index: StructureIndex,
    run: _Run,
    promises: Mapping[str, list[Commitment]],
    entries: list[tuple[float, int, str]],
    root: str | None,
) -> Evaluation:
    results = run.results
    touched = set(run.touched)
    for label in promises:
        node = index.nodes.get(label)
        if node is not None and node.is_nonlocal:
            index.mark_ancestors(label, touched)
    qualities: dict[str, Distribution] = {}

    def quality_of(label: str) -> Distribution:
        if label not in touched:
            return _ZERO  # nothing ran at or below it and nothing is promised there
        cached = qualities.get(label)
        if cached is not None:
            return cached
        node = index.nodes[label]
        if node.is_nonlocal:
            value = _committed_quality(index, promises, label)
        elif isinstance(node, Method):
            result = results.get(label)
            value = result.quality if result is not None else _ZERO
        else:
            qualities[label] = _ZERO  # guards against cycles in unvalidated input
            children = []
            for child in node.subtasks:
                executed, start, finish = _span(index, results, touched, child)
                child_node = index.nodes[child]
                if child_node.is_nonlocal:
                    executed = _committed_quality(index, promises, child).max > 0.0
                children.append(
                    _Child(
                        quality_of(child).scale(child_node.weighting_factor),
                        1.0 if executed else 0.0,
                        start,
                        finish,
                    )
                )
            value = _accumulate(node.qaf, children)
        qualities[label] = value
        return value

    for label in touched:
        quality_of(label)
    if root is not None:
        if root not in index.nodes:
            raise EvaluationError(f"root {root!r} is not a node")
        quality = quality_of(root)
    else:
        quality = _ZERO
        for group in index.groups:
            quality = quality + quality_of(group)
    cost = _ZERO
    finish_by_agent: dict[str, Distribution] = {}
    for result in results.values():
        cost = cost + result.cost
        finish_by_agent[result.agent] = result.finish
    start = entries[0][0] if entries else 0.0
    finish = Distribution.point(start)
    for last in finish_by_agent.values():
        finish = finish.maximum(last)
    return Evaluation(
        methods=MappingProxyType(results),
        node_quality=_NodeQualities(qualities, index.nodes),
        quality=quality,
        cost=cost,
        duration=finish + (-start),
        finish=finish,
        start=start,
    )


@final
class _NodeQualities(Mapping[str, Distribution]):
    """Every node's quality, read-only; nodes nothing touched have quality 0.

    Only the touched nodes are computed, so evaluating a short schedule on a big
    structure costs what the schedule touches, not the size of the structure.
    """

    __slots__ = ("_computed", "_nodes")

    def __init__(
        self, computed: dict[str, Distribution], nodes: Mapping[str, Task | Method]
    ) -> None:
        self._computed = computed
        self._nodes = nodes

    def __getitem__(self, label: str) -> Distribution:
        value = self._computed.get(label)
        if value is not None:
            return value
        if label in self._nodes:
            return _ZERO
        raise KeyError(label)

    def __iter__(self) -> Iterator[str]:
        return iter(self._nodes)

    def __len__(self) -> int:
        return len(self._nodes)


def _committed_quality(
    index: StructureIndex, promises: Mapping[str, list[Commitment]], label: str
) -> Distribution:
    _, deadline = index.window(label)
    for commitment in promises.get(label, ()):
        if commitment.type not in _DELIVERING:
            continue
        due = commitment.deadline if commitment.deadline is not None else float("inf")
        if due <= deadline + _EPSILON:
            return Distribution.point(commitment.minimum_quality)
    return _ZERO
