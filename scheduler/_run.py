"""One scheduling run's shared state: inputs, the schedules built, rating and ranking.

Both schedulers (:mod:`scheduler.dtc` and :mod:`scheduler.exhaustive`) build
schedules into a :class:`Run`, which evaluates each distinct one once with
``taems.evaluate``, keeps those that honour the agent's obligations, and ranks
them with :func:`scheduler.rate` at the end.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence

from scheduler._adapter import ROOT, view_of
from scheduler._view import View
from scheduler.alternatives import Alternative
from scheduler.construction import Window, place, precedences
from scheduler.criteria import Criteria
from scheduler.rating import UNACCEPTABLE, rate
from scheduler.result import Element, Schedule, ScheduleResult, ScheduleStatus
from taems.evaluation import Evaluation, Observed, evaluate
from taems.model import Commitment, Structure

__all__: list[str] = []

Clock = Callable[[], float]
"""A monotonic time source in seconds (``time.monotonic`` or a test's fake clock)."""

IMPROVE_AT_MOST = 12
"""Schedules with at most this many methods get the improvement pass."""

IMPROVE_TRIALS = 150
"""The most orders the improvement pass evaluates in one run (it bounds its cost)."""

IMPROVE_WORK = 40_000
"""Trials × structure nodes the improvement pass may spend: each trial is one
``taems.evaluate``, whose cost grows with the whole structure, so on large
structures the pass tries fewer orders."""

_IMPROVE_TOP = 3  # how many of the best schedules the improvement pass starts from
_EPSILON = 1e-9  # tolerance on times, as taems.evaluate uses


class Timer:
    """The anytime budget, measured on an injected clock.

    ``expired_once`` stays true once the budget was found spent, so the result's
    status tells whether any work was cut short.
    """

    def __init__(self, budget: float | None, clock: Clock | None) -> None:
        if budget is not None and clock is None:
            raise ValueError("budget: a clock is required to measure it (pass clock=...)")
        self.clock = clock
        self.until = clock() + budget if clock is not None and budget is not None else None
        self.expired_once = False

    def expired(self) -> bool:
        """Whether the budget is spent (always false without a budget)."""
        if self.until is None or self.clock is None:
            return False
        if self.clock() >= self.until:
            self.expired_once = True
        return self.expired_once


class Run:
    """One scheduling run's shared inputs and the schedules built so far."""

    def __init__(
        self,
        structure: Structure,
        criteria: Criteria,
        agent: str | None,
        commitments: Sequence[Commitment],
        now: float,
        executed: Mapping[str, Observed],
    ) -> None:
        self.structure = structure
        self.criteria = criteria
        self.commitments = tuple(commitments)
        self.now = now
        self.executed = dict(executed)
        every = (*structure.commitments, *self.commitments)
        self.view: View = view_of(structure, agent, extra=(c.task for c in every))
        self.root = None if self.view.root == ROOT else self.view.root
        self.promises, self.obligations = windows(self.view, every)
        self.done_quality = {k: o.quality for k, o in self.executed.items()}
        self.done_ratio = {
            k: (o.quality / self.view.methods[k].max_quality)
            if k in self.view.methods and self.view.methods[k].max_quality > 0
            else 0.0
            for k, o in self.executed.items()
        }
        # Every evaluation made (a cache), and the schedules the result ranks.
        self.built: dict[tuple[tuple[str, float], ...], tuple[tuple[Element, ...], Evaluation]] = {}
        self.kept: list[tuple[tuple[str, float], ...]] = []

    def candidates(self, root_alternatives: Iterable[Alternative]) -> list[frozenset[str]]:
        """Root alternatives with obligations added; at least one (maybe empty) candidate."""
        forced: set[str] = set()
        for label in self.obligations:
            forced.add(label)
        result: list[frozenset[str]] = []
        for alt in root_alternatives:
            methods = alt.methods | forced
            if methods not in result:
                result.append(methods)
        if not result:
            result.append(frozenset(forced))
        return result

    def add(self, elements: tuple[Element, ...], *, keep: bool = True) -> Evaluation:
        """Evaluate ``elements`` (once per distinct schedule); ``keep`` ranks it in the result."""
        key = tuple((e.method, e.start) for e in elements)
        known = self.built.get(key)
        if known is None:
            evaluation = evaluate(
                self.structure,
                key,
                commitments=self.commitments,
                executed=self.executed or None,
                root=self.root,
            )
            self.built[key] = (elements, evaluation)
        else:
            evaluation = known[1]
        if keep and key not in self.kept and self.keeps_obligations(evaluation):
            self.kept.append(key)
        return evaluation

    def keeps_obligations(self, evaluation: Evaluation) -> bool:
        """Whether every obligation's method runs inside its window."""
        for label, window in self.obligations.items():
            result = evaluation.methods.get(label)
            if result is None:
                return False
            if result.expected_start + _EPSILON < window.est:
                return False
            if result.expected_finish > window.deadline + _EPSILON:
                return False
        return True

    def better(self, challenger: Evaluation, incumbent: Evaluation) -> bool:
        """Whether ``challenger`` rates above ``incumbent`` when the two are compared."""
        ratings = rate([_metrics(challenger), _metrics(incumbent)], self.criteria)
        return ratings[0] > ratings[1]

    def improve(self, timer: Timer) -> None:
        """Move single methods of the best small schedules while that helps.

        A move that would break a hard precedence (an enabler before what it
        enables, a ``q_seq_*`` task's children in listed order) is not tried, so
        the pass refines an order inside the rules construction follows.
        """
        ranked = self._ranked()
        allowed = min(IMPROVE_TRIALS, IMPROVE_WORK // max(1, len(self.structure.nodes)))
        trials = 0
        for elements, evaluation in ranked[:_IMPROVE_TOP]:
            sequence = [e.method for e in elements]
            if not 1 < len(sequence) <= IMPROVE_AT_MOST:
                continue
            chosen = frozenset(sequence)
            after = precedences(self.view, sequence)
            improved = True
            while improved:
                improved = False
                for i in range(len(sequence)):
                    for j in range(len(sequence)):
                        if i == j or not _movable(sequence, i, j, after):
                            continue
                        if timer.expired() or trials >= allowed:
                            return
                        trials += 1
                        trial = sequence[:i] + sequence[i + 1 :]
                        trial.insert(j, sequence[i])
                        placed = place(
                            self.view,
                            trial,
                            now=self.now,
                            chosen=chosen,
                            promises=self.promises,
                            obligations=self.obligations,
                            done=self.done_ratio,
                        )
                        candidate = self.add(placed, keep=False)
                        if self.keeps_obligations(candidate) and self.better(candidate, evaluation):
                            self.add(placed)
                            sequence, evaluation, improved = trial, candidate, True
                            break
                    if improved:
                        break

    def _ranked(self) -> list[tuple[tuple[Element, ...], Evaluation]]:
        entries = [self.built[key] for key in self.kept]
        ratings = rate([_metrics(e) for _, e in entries], self.criteria)
        order = sorted(range(len(entries)), key=lambda i: -ratings[i])
        return [entries[i] for i in order]

    def result(self, *, timed_out: bool) -> ScheduleResult:
        """Rate the kept schedules together and rank them, best first."""
        entries = [self.built[key] for key in self.kept]
        ratings = rate([_metrics(e) for _, e in entries], self.criteria)
        order = sorted(range(len(entries)), key=lambda i: -ratings[i])
        ranked = tuple(_schedule(*entries[i], ratings[i]) for i in order)
        if not ranked:
            status = ScheduleStatus.INFEASIBLE
        elif ranked[0].rating == UNACCEPTABLE:
            status = ScheduleStatus.NO_QUALITY
        elif timed_out:
            status = ScheduleStatus.TIMED_OUT
        else:
            status = ScheduleStatus.SOLVED
        return ScheduleResult(status=status, ranked=ranked)


def _movable(sequence: Sequence[str], i: int, j: int, after: Mapping[str, set[str]]) -> bool:
    """Whether moving ``sequence[i]`` to position ``j`` keeps every precedence in ``after``.

    The move changes only the order of the moved method and those it passes over,
    so only those pairs are checked; a precedence the sequence already breaks (a
    cycle of enables) does not forbid other moves.
    """
    moved = sequence[i]
    if j > i:
        return not any(p in after[moved] for p in sequence[i + 1 : j + 1])
    return not any(moved in after[p] for p in sequence[j:i])


def windows(
    view: View, commitments: Iterable[Commitment]
) -> tuple[dict[str, Window], dict[str, Window]]:
    """Split commitments into promises (on nonlocal methods) and obligations (on local ones).

    A commitment on a method the agent runs itself is an obligation: the method
    is scheduled inside the window. Any other commitment on a method of the view
    is a promise from another agent. When several apply to one method the
    narrowest window wins (the latest EST, the earliest deadline).
    """
    promises: dict[str, Window] = {}
    obligations: dict[str, Window] = {}
    for commitment in commitments:
        method = view.methods.get(commitment.task)
        if method is None:
            continue
        target = obligations if method.local else promises
        window = Window(
            est=commitment.earliest_start_time or 0.0,
            deadline=commitment.deadline if commitment.deadline is not None else float("inf"),
        )
        known = target.get(commitment.task)
        if known is not None:
            window = Window(max(known.est, window.est), min(known.deadline, window.deadline))
        target[commitment.task] = window
    return promises, obligations


class _Metrics:
    """An evaluation seen as a rateable value."""

    __slots__ = ("quality", "cost", "duration", "quality_sd", "cost_sd", "duration_sd")

    def __init__(self, evaluation: Evaluation) -> None:
        schedule = _schedule((), evaluation, 0.0)
        self.quality = schedule.quality
        self.cost = schedule.cost
        self.duration = schedule.duration
        self.quality_sd = schedule.quality_sd
        self.cost_sd = schedule.cost_sd
        self.duration_sd = schedule.duration_sd


def _metrics(evaluation: Evaluation) -> _Metrics:
    return _Metrics(evaluation)


def _schedule(elements: tuple[Element, ...], evaluation: Evaluation, rating: float) -> Schedule:
    """A result schedule whose times and figures are the evaluation's."""
    timed = tuple(
        sorted(
            (
                Element(e.method, r.expected_start, r.expected_finish)
                for e in elements
                if (r := evaluation.methods.get(e.method)) is not None
            ),
            key=lambda e: (e.start, e.finish),
        )
    )
    return Schedule(
        elements=timed,
        quality=evaluation.expected_quality,
        cost=evaluation.expected_cost,
        duration=evaluation.expected_duration,
        finish_time=evaluation.expected_finish,
        quality_distribution=evaluation.quality,
        cost_distribution=evaluation.cost,
        duration_distribution=evaluation.duration,
        rating=rating,
    )
