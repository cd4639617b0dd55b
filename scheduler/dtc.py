"""The Design-to-Criteria heuristic scheduler.

The four steps of ``TAEMS.md`` section 6: alternatives bottom-up by QAF
(:mod:`scheduler.alternatives`), criteria-directed focusing (the best ``focus``
alternatives survive at every node), schedule construction for each surviving
root alternative (:mod:`scheduler.construction`), and rating and selection of
the schedules by :func:`scheduler.rate` over their ``taems.evaluate`` results.
A final improvement pass tries moving single methods to other positions in the
best small schedules (within ``IMPROVE_TRIALS`` and ``IMPROVE_WORK``), since
the construction's order is only a heuristic.

Anytime: with a ``budget`` the run checks the injected ``clock`` between units of
work (one schedule built and evaluated, one improvement step tried) and, when
the budget is spent, returns what it has with status ``TIMED_OUT``. The first
schedule is always built, so a result has a ``best`` unless no schedule keeps
the agent's obligations (``INFEASIBLE``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from scheduler._run import IMPROVE_AT_MOST, IMPROVE_TRIALS, IMPROVE_WORK, Clock, Run, Timer
from scheduler.alternatives import alternatives
from scheduler.construction import construct
from scheduler.criteria import Criteria
from scheduler.result import ScheduleResult
from taems.evaluation import Observed
from taems.model import Commitment, Structure

__all__ = [
    "DEFAULT_FOCUS",
    "IMPROVE_AT_MOST",
    "IMPROVE_TRIALS",
    "IMPROVE_WORK",
    "Clock",
    "schedule",
]

DEFAULT_FOCUS = 8
"""Alternatives kept at each node when focusing."""


def schedule(
    structure: Structure,
    criteria: Criteria,
    *,
    agent: str | None = None,
    commitments: Sequence[Commitment] = (),
    now: float = 0.0,
    executed: Mapping[str, Observed] | None = None,
    budget: float | None = None,
    clock: Clock | None = None,
    focus: int = DEFAULT_FOCUS,
) -> ScheduleResult:
    """Schedule ``agent``'s task groups in ``structure`` by ``criteria``.

    Args:
        structure: A validated TAEMS structure (one agent's view or several agents').
        criteria: What a good schedule is.
        agent: Whose task groups to schedule; ``None`` schedules every task group
            and treats every method not marked nonlocal as local (all on one
            timeline, one method at a time).
        commitments: Commitments besides the structure's own. One on a method this
            agent runs is an obligation (the method is scheduled inside its window);
            one on a nonlocal method is a promise (what it enables can run).
        now: Nothing new starts earlier (replanning).
        executed: Methods already run, with observed outcomes (replanning): they
            are not scheduled again, and their quality and NLEs count.
        budget: Seconds of search allowed; ``None`` runs the search to the end.
        clock: The time source the budget is measured on; required with ``budget``.
        focus: Alternatives kept at each node (>= 1).

    Returns:
        Every distinct schedule built, rated relative to each other, best first.

    Raises:
        ValueError: ``budget`` without ``clock``, ``focus`` < 1, or an agent with
            no task group.
    """
    if focus < 1:
        raise ValueError(f"focus: expected an integer >= 1, got {focus}")
    timer = Timer(budget, clock)
    run = Run(structure, criteria, agent, commitments, now, executed or {})
    candidates = run.candidates(
        alternatives(
            run.view,
            criteria,
            focus=focus,
            available=run.promises.__contains__,
            done=run.done_quality,
        )[run.view.root]
    )
    for position, methods in enumerate(candidates):
        if position > 0 and timer.expired():
            break
        run.add(
            construct(
                run.view,
                methods,
                now=now,
                promises=run.promises,
                obligations=run.obligations,
                done=run.done_ratio,
            )
        )
    if not timer.expired():
        run.improve(timer)
    return run.result(timed_out=timer.expired_once)
