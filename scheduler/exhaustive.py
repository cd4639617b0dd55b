"""The exhaustive reference scheduler, for small structures.

It searches the whole space the heuristic searches a part of: every alternative
the QAFs allow (no focusing; ``q_sum`` takes every non-empty combination), each
in every order of its methods, each order timed as early as possible by the
same placement rule. Tests and ``benchmarks/scheduler.py`` use it to measure how
close :func:`scheduler.schedule` gets to the best rating; it shares the
placement rule with the heuristic (so the comparison is about the search, not
about timing) and nothing else.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from itertools import permutations

from scheduler._run import Run
from scheduler.alternatives import alternatives
from scheduler.construction import place
from scheduler.criteria import Criteria
from scheduler.result import ScheduleResult
from taems.evaluation import Observed
from taems.model import Commitment, Structure

__all__ = ["MAX_SEQUENCES", "TooLargeError", "exhaustive_schedule", "sequence_count"]

MAX_SEQUENCES = 50_000
"""The most orders the exhaustive scheduler will try before refusing."""


class TooLargeError(ValueError):
    """The structure has too many orders to try exhaustively."""


def sequence_count(
    structure: Structure,
    *,
    agent: str | None = None,
    commitments: Sequence[Commitment] = (),
) -> int:
    """How many orders :func:`exhaustive_schedule` would try on this input."""
    run = Run(structure, Criteria(), agent, commitments, 0.0, {})
    return sum(math.factorial(len(todo)) for todo in _todo_sets(run))


def exhaustive_schedule(
    structure: Structure,
    criteria: Criteria,
    *,
    agent: str | None = None,
    commitments: Sequence[Commitment] = (),
    now: float = 0.0,
    executed: Mapping[str, Observed] | None = None,
    limit: int = MAX_SEQUENCES,
) -> ScheduleResult:
    """Try every alternative in every order; return them all, rated and ranked.

    Args:
        structure: A small validated structure.
        criteria: What a good schedule is.
        agent: As for :func:`scheduler.schedule`.
        commitments: As for :func:`scheduler.schedule`.
        now: As for :func:`scheduler.schedule`.
        executed: As for :func:`scheduler.schedule`.
        limit: Refuse inputs with more orders than this.

    Raises:
        TooLargeError: more than ``limit`` orders to try.
    """
    run = Run(structure, criteria, agent, commitments, now, executed or {})
    todo_sets = _todo_sets(run)
    total = sum(math.factorial(len(todo)) for todo in todo_sets)
    if total > limit:
        raise TooLargeError(f"{total} orders to try, more than the limit of {limit}")
    for chosen, todo in zip(_chosen_sets(run), todo_sets, strict=True):
        for sequence in permutations(todo):
            run.add(
                place(
                    run.view,
                    sequence,
                    now=now,
                    chosen=chosen,
                    promises=run.promises,
                    obligations=run.obligations,
                    done=run.done_ratio,
                )
            )
    return run.result(timed_out=False)


def _chosen_sets(run: Run) -> list[frozenset[str]]:
    every = alternatives(
        run.view,
        run.criteria,
        focus=1,
        available=run.promises.__contains__,
        done=run.done_quality,
        keep_all=True,
    )[run.view.root]
    return run.candidates(every)


def _todo_sets(run: Run) -> list[tuple[str, ...]]:
    view = run.view
    return [
        tuple(
            sorted(
                (m for m in chosen if view.methods[m].local and m not in run.done_ratio),
                key=lambda m: view.methods[m].order,
            )
        )
        for chosen in _chosen_sets(run)
    ]
