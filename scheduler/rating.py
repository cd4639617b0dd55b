"""The Design-to-Criteria relative rating.

A rating says how good a schedule is *compared with the others on the table*:
each criterion is normalised over the set being compared, so adding or removing
a candidate can change every rating. ``../shared/TAEMS.md`` section 6 gives the
formula (checked against real DTC output)::

    rating(s) = w_Q·(E[Q] − min E[Q]) / (max E[Q] − min E[Q])
              + w_C·(max E[C] − E[C]) / (max E[C] − min E[C])
              + w_D·(max E[D] − E[D]) / (max E[D] − min E[D])

A criterion on which all candidates tie contributes 0, and a schedule with zero
expected quality is rated −1. The certainty bank adds the same normalised term
for each standard deviation (smaller is better).

**[agentrt]** choices made here:

* A schedule that misses the criteria's quality threshold or exceeds a cost or
  duration limit is also rated −1: it is not acceptable.
* The minima and maxima run over the *acceptable* schedules only, so an
  unacceptable one cannot stretch the scale of the others.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple, Protocol

from scheduler.criteria import Criteria

__all__ = ["UNACCEPTABLE", "Metrics", "Rateable", "acceptable", "rate"]

UNACCEPTABLE = -1.0
"""The rating of a schedule with zero quality or outside the criteria's bounds."""


class Rateable(Protocol):
    """Anything with expected values and spreads: a ``Schedule`` or ``Metrics``."""

    @property
    def quality(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def quality_sd(self) -> float: ...
    @property
    def cost_sd(self) -> float: ...
    @property
    def duration_sd(self) -> float: ...


class Metrics(NamedTuple):
    """Expected quality, cost and duration (and their standard deviations) of a candidate.

    >>> Metrics(quality=7.0, cost=11.0, duration=11.0).quality_sd
    0.0
    """

    quality: float
    cost: float
    duration: float
    quality_sd: float = 0.0
    cost_sd: float = 0.0
    duration_sd: float = 0.0


def acceptable(candidate: Rateable, criteria: Criteria) -> bool:
    """Whether ``candidate`` earns quality and stays inside the criteria's bounds."""
    if candidate.quality <= 0:
        return False
    if criteria.quality_threshold is not None and candidate.quality < criteria.quality_threshold:
        return False
    if criteria.cost_limit is not None and candidate.cost > criteria.cost_limit:
        return False
    return criteria.duration_limit is None or candidate.duration <= criteria.duration_limit


# (weight name, value of a candidate, True when more is better)
_TERMS: tuple[tuple[str, Callable[[Rateable], float], bool], ...] = (
    ("quality", lambda c: c.quality, True),
    ("cost", lambda c: c.cost, False),
    ("duration", lambda c: c.duration, False),
    ("quality_certainty", lambda c: c.quality_sd, False),
    ("cost_certainty", lambda c: c.cost_sd, False),
    ("duration_certainty", lambda c: c.duration_sd, False),
)


def rate(candidates: Sequence[Rateable], criteria: Criteria) -> list[float]:
    """Rate each candidate relative to the others, in the order given.

    Args:
        candidates: The set compared; the scale of every criterion comes from it.
        criteria: The weights and bounds.

    Returns:
        One rating per candidate: ``-1.0`` for an unacceptable one, otherwise a
        number in ``[0, sum of weights]`` (the best possible candidate on every
        criterion gets the sum of the weights).

    >>> alone = Metrics(quality=7.0, cost=11.0, duration=11.0)
    >>> helped = Metrics(quality=11.0, cost=6.0, duration=6.0)
    >>> rate([alone, helped], Criteria(quality=0.5, duration=0.4, cost=0.1))
    [0.0, 1.0]
    """
    ok = [acceptable(c, criteria) for c in candidates]
    pool = [c for c, good in zip(candidates, ok, strict=True) if good]
    ratings = [0.0 if good else UNACCEPTABLE for good in ok]
    if not pool:
        return ratings
    weights = criteria.weights()
    for name, value, more_is_better in _TERMS:
        weight = weights[name]
        if weight == 0:
            continue
        values = [value(c) for c in pool]
        low, high = min(values), max(values)
        if high == low:
            continue
        for index, candidate in enumerate(candidates):
            if not ok[index]:
                continue
            v = value(candidate)
            share = (v - low) / (high - low) if more_is_better else (high - v) / (high - low)
            ratings[index] += weight * share
    return ratings
