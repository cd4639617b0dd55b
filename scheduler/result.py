"""What a scheduler returns: a status, and ranked schedules with their metrics.

A :class:`Schedule`'s expected values and distributions are exactly what
``taems.evaluate`` reported for its elements; the scheduler never computes them
itself. Its ``rating`` is relative to the other schedules of the same result
(``scheduler.rating``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import NamedTuple, final

from taems.distribution import Distribution

__all__ = ["Element", "Schedule", "ScheduleResult", "ScheduleStatus"]


class Element(NamedTuple):
    """One scheduled method: its label and planned start and finish times.

    >>> Element("Move-To-Blockage", 0.0, 1.0).finish
    1.0
    """

    method: str
    start: float
    finish: float


def _sd(distribution: Distribution) -> float:
    mean = distribution.expected
    variance = sum(p * (v - mean) ** 2 for v, p in distribution)
    return math.sqrt(max(0.0, variance))


@final
@dataclass(frozen=True, slots=True)
class Schedule:
    """A timed sequence of methods with its evaluated quality, cost and duration.

    Invariants: ``elements`` are in start order; ``quality``, ``cost`` and
    ``duration`` are the expected values of the three distributions;
    ``duration`` is the makespan from the time the schedule was made for
    (``finish_time − now``).

    Attributes:
        elements: The methods with planned start and finish.
        quality: Expected quality of the agent's root(s).
        cost: Expected total cost of the agent's methods.
        duration: Expected makespan.
        finish_time: Expected finish of the last element (``now`` when empty).
        quality_distribution: The root quality's distribution.
        cost_distribution: The total cost's distribution.
        duration_distribution: The makespan's distribution.
        rating: The DTC rating among the schedules of the same result.
    """

    elements: tuple[Element, ...]
    quality: float
    cost: float
    duration: float
    finish_time: float
    quality_distribution: Distribution
    cost_distribution: Distribution
    duration_distribution: Distribution
    rating: float

    @property
    def methods(self) -> tuple[str, ...]:
        """The methods' labels in start order."""
        return tuple(e.method for e in self.elements)

    @property
    def quality_sd(self) -> float:
        """Standard deviation of quality (the certainty bank rates it)."""
        return _sd(self.quality_distribution)

    @property
    def cost_sd(self) -> float:
        """Standard deviation of cost."""
        return _sd(self.cost_distribution)

    @property
    def duration_sd(self) -> float:
        """Standard deviation of duration."""
        return _sd(self.duration_distribution)


class ScheduleStatus(enum.Enum):
    """How a scheduling run ended."""

    SOLVED = enum.auto()
    """The search ran to the end; ``best`` is its best schedule."""
    TIMED_OUT = enum.auto()
    """The budget ran out; ``best`` is the best schedule found until then."""
    NO_QUALITY = enum.auto()
    """No schedule found earns quality (or meets the criteria's bounds)."""
    INFEASIBLE = enum.auto()
    """No schedule keeps every obligation (a committed method inside its window)."""


@final
@dataclass(frozen=True, slots=True)
class ScheduleResult:
    """The outcome of a scheduling run.

    Invariants: ``ranked`` is ordered by rating, best first (ties in the order the
    schedules were built, so the result is deterministic); ``best`` is
    ``ranked[0]`` when there is one.

    Attributes:
        status: How the run ended.
        ranked: Every distinct schedule built, best first.
    """

    status: ScheduleStatus
    ranked: tuple[Schedule, ...]

    @property
    def best(self) -> Schedule | None:
        """The top-rated schedule, or ``None`` when the run is ``INFEASIBLE``."""
        return self.ranked[0] if self.ranked else None
