"""The user's criteria: what a good schedule is, as Design-to-Criteria sliders.

DTC (Wagner, Garvey and Lesser) describes a user's preferences with banks of
sliders. The *goodness* bank weighs expected quality, cost and duration; it is the
bank the paper's example uses (quality 0.5, duration 0.4, cost 0.1). The
*certainty* bank weighs how certain each of the three is (a smaller standard
deviation is better). The *thresholds and limits* bank sets hard bounds: a
schedule below the quality threshold or above a cost or duration limit is not
acceptable at all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import final

__all__ = ["Criteria", "CriteriaError"]


class CriteriaError(ValueError):
    """Criteria that cannot rate anything (a negative or non-finite weight, or no weight)."""


@final
@dataclass(frozen=True, slots=True)
class Criteria:
    """The weights and bounds a schedule is rated by.

    Weights are used as given; they need not sum to 1 (the paper's do). The
    requester's default gain function reads ``quality`` directly, so the paper's
    gain of 2.0 is ``0.5 × (11 − 7)``.

    Invariants: every weight is finite and >= 0, and at least one weight is > 0;
    bounds are ``None`` (no bound) or finite.

    Attributes:
        quality: Weight of expected quality (more is better).
        duration: Weight of expected duration (less is better).
        cost: Weight of expected cost (less is better).
        quality_certainty: Weight of the quality's standard deviation (less is better).
        duration_certainty: Weight of the duration's standard deviation.
        cost_certainty: Weight of the cost's standard deviation.
        quality_threshold: Expected quality a schedule must reach to be acceptable.
        duration_limit: Expected duration a schedule must not exceed.
        cost_limit: Expected cost a schedule must not exceed.

    >>> Criteria(quality=0.5, duration=0.4, cost=0.1).quality
    0.5
    """

    quality: float = 1.0
    duration: float = 0.0
    cost: float = 0.0
    quality_certainty: float = 0.0
    duration_certainty: float = 0.0
    cost_certainty: float = 0.0
    quality_threshold: float | None = None
    duration_limit: float | None = None
    cost_limit: float | None = None

    def __post_init__(self) -> None:
        weights = self.weights()
        for name, weight in weights.items():
            if not math.isfinite(weight) or weight < 0:
                raise CriteriaError(
                    f"criteria weight {name!r}: expected a finite number >= 0, got {weight!r}"
                )
        if not any(weights.values()):
            raise CriteriaError("criteria: expected at least one weight > 0, got all 0")
        for name in ("quality_threshold", "duration_limit", "cost_limit"):
            bound = getattr(self, name)
            if bound is not None and not math.isfinite(bound):
                raise CriteriaError(
                    f"criteria bound {name!r}: expected a finite number, got {bound!r}"
                )

    def weights(self) -> dict[str, float]:
        """Every weight by field name, in declaration order."""
        return {
            "quality": self.quality,
            "duration": self.duration,
            "cost": self.cost,
            "quality_certainty": self.quality_certainty,
            "duration_certainty": self.duration_certainty,
            "cost_certainty": self.cost_certainty,
        }

    @classmethod
    def parse(cls, text: str) -> Criteria:
        """Parse ``"quality=0.5,duration=0.4,cost=0.1"`` (the CLI's ``--criteria``).

        Fields left out keep a weight of 0 (bounds: no bound), so the text says
        the whole preference.

        Raises:
            CriteriaError: naming the item that is not ``field=number`` or the
                field that does not exist.

        >>> Criteria.parse("quality=0.5,duration=0.4,cost=0.1").duration
        0.4
        """
        values: dict[str, float] = {
            "quality": 0.0,
            "duration": 0.0,
            "cost": 0.0,
        }
        known = set(cls.__dataclass_fields__)
        for item in (part.strip() for part in text.split(",")):
            if not item:
                continue
            name, sep, raw = item.partition("=")
            name = name.strip()
            if not sep:
                raise CriteriaError(f"criteria item {item!r}: expected field=number")
            if name not in known:
                raise CriteriaError(
                    f"criteria item {item!r}: unknown field {name!r}, expected one of "
                    + ", ".join(sorted(known))
                )
            try:
                values[name] = float(raw)
            except ValueError:
                raise CriteriaError(
                    f"criteria item {item!r}: expected a number after '=', got {raw.strip()!r}"
                ) from None
        return cls(**values)
