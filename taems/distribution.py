"""Discrete probability distributions: the value type of every TAEMS quantity.

TAEMS writes quality, cost, duration, delays and powers as value/probability pairs:
the paper's "quality (25% 0)(75% 10.0)" is ``Distribution([(0.0, 0.25), (10.0, 0.75)])``.

Exactness **[agentrt]**: values and probabilities are floats. Construction checks
that the probabilities sum to 1 within :data:`PROBABILITY_TOLERANCE` (an absolute
1e-6, loose enough for ``0.1 0.2 0.7`` written in decimal, tight enough to catch a
missing pair). We never mix in ``Fraction``: evaluation has to be fast.

Support bound **[agentrt]**: sums of many distributions grow without bound (the
cost of a 10,000-method schedule). Results of :meth:`Distribution.__add__`,
:meth:`maximum` and :meth:`minimum` with more than :data:`MAX_SUPPORT` points are
reduced by binning the support into :data:`MAX_SUPPORT` equal-width intervals and
putting each interval's mass at its conditional mean. The expected value is kept
exactly (up to float rounding), and so are the minimum and maximum within one bin.

Invariants of every instance: at least one point; values strictly increasing;
every probability > 0; probabilities sum to 1 within the tolerance.
"""

from __future__ import annotations

import math
import operator
from bisect import bisect_right
from collections.abc import Callable, Iterable, Iterator
from typing import final

import numpy as np
from numpy.typing import NDArray
from pydantic import GetCoreSchemaHandler, GetJsonSchemaHandler
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import core_schema

from taems._exceptions import DistributionError

__all__ = ["MAX_SUPPORT", "PROBABILITY_TOLERANCE", "Distribution"]

PROBABILITY_TOLERANCE = 1e-6
"""Largest allowed ``|sum(probabilities) - 1|`` when a distribution is built."""

MAX_SUPPORT = 32
"""Most points a combined distribution keeps (see the module docstring)."""

_NUMPY_FROM = 24
"""Convolutions with more products than this run in numpy (faster past that size)."""


@final
class Distribution:
    """An immutable discrete distribution over floats.

    >>> q = Distribution([(0.0, 0.25), (10.0, 0.75)])
    >>> q.expected
    7.5
    >>> (q + Distribution.point(1.0)).pairs
    ((1.0, 0.25), (11.0, 0.75))
    >>> q.scale(2.0).max
    20.0

    Args:
        pairs: (value, probability) pairs in any order; equal values are merged and
            zero-probability pairs dropped.

    Raises:
        DistributionError: no pairs, a negative or non-finite number, or
            probabilities not summing to 1.
    """

    __slots__ = ("_values", "_probs", "_hash", "_mean")

    _values: tuple[float, ...]
    _probs: tuple[float, ...]

    def __init__(self, pairs: Iterable[tuple[float, float]]) -> None:
        merged: dict[float, float] = {}
        total = 0.0
        count = 0
        for value, prob in pairs:
            value = float(value)
            prob = float(prob)
            count += 1
            if not math.isfinite(value) or not math.isfinite(prob):
                raise DistributionError(f"pair ({value}, {prob}) is not finite")
            if prob < 0.0:
                raise DistributionError(f"probability {prob} of value {value} is negative")
            total += prob
            if prob > 0.0:
                merged[value] = merged.get(value, 0.0) + prob
        if count == 0:
            raise DistributionError("a distribution needs at least one (value, probability) pair")
        if abs(total - 1.0) > PROBABILITY_TOLERANCE:
            raise DistributionError(
                f"probabilities sum to {total:.9g}, expected 1 within {PROBABILITY_TOLERANCE}"
            )
        items = sorted(merged.items())
        self._values = tuple(v for v, _ in items)
        self._probs = tuple(p for _, p in items)
        self._hash: int | None = None
        self._mean: float | None = None

    @classmethod
    def _trusted(cls, values: tuple[float, ...], probs: tuple[float, ...]) -> Distribution:
        """Build from already sorted, merged, positive pairs (the fast internal path)."""
        self = object.__new__(cls)
        self._values = values
        self._probs = probs
        self._hash = None
        self._mean = None
        return self

    @classmethod
    def _from_mass(cls, mass: dict[float, float]) -> Distribution:
        """Build from a value -> probability map, dropping zeros and bounding the support."""
        items = sorted(mass.items())
        if min(mass.values()) <= 0.0:
            items = [(v, p) for v, p in items if p > 0.0]
            if not items:
                return cls._trusted((0.0,), (1.0,))
        if len(items) > MAX_SUPPORT:
            items = _bin(items)
        values, probs = zip(*items, strict=True)
        return cls._trusted(values, probs)

    @classmethod
    def _from_arrays(
        cls, values: NDArray[np.float64], probs: NDArray[np.float64], low: float, high: float
    ) -> Distribution:
        """Build from unsorted arrays (equal values allowed) with known bounds."""
        if high == low:
            return cls.point(low)
        if len(values) <= MAX_SUPPORT:
            support, inverse = np.unique(values, return_inverse=True)
            mass = np.bincount(inverse, probs)
            keep = mass > 0.0
            return cls._trusted(tuple(support[keep].tolist()), tuple(mass[keep].tolist()))
        index = ((values - low) * (MAX_SUPPORT / (high - low))).astype(np.intp)
        np.minimum(index, MAX_SUPPORT - 1, out=index)
        mass = np.bincount(index, probs, minlength=MAX_SUPPORT)
        moment = np.bincount(index, values * probs, minlength=MAX_SUPPORT)
        keep = mass > 0.0
        return cls._trusted(tuple((moment[keep] / mass[keep]).tolist()), tuple(mass[keep].tolist()))

    @classmethod
    def point(cls, value: float) -> Distribution:
        """The distribution that is ``value`` with certainty."""
        return cls._trusted((float(value),), (1.0,))

    @classmethod
    def from_flat(cls, numbers: Iterable[float]) -> Distribution:
        """Build from TTAEMS's flat ``value probability value probability ...`` list."""
        flat = [float(x) for x in numbers]
        if len(flat) % 2 != 0:
            raise DistributionError(f"{len(flat)} numbers given, expected value/probability pairs")
        values = tuple(flat[0::2])
        probs = tuple(flat[1::2])
        # Fast path for the usual case: increasing values, positive probabilities.
        if (
            values
            and min(probs) > 0.0
            and (len(values) == 1 or all(map(operator.lt, values, values[1:])))
            and math.isfinite(math.fsum(flat))
            and abs(math.fsum(probs) - 1.0) <= PROBABILITY_TOLERANCE
        ):
            return cls._trusted(values, probs)
        return cls(zip(values, probs, strict=True))

    @classmethod
    def mixture(cls, components: Iterable[tuple[float, Distribution]]) -> Distribution:
        """The distribution that is ``d`` with probability ``w`` for each ``(w, d)``.

        The weights must sum to 1 (within the tolerance); this is how outcomes with
        densities combine into a method's marginal quality.
        """
        mass: dict[float, float] = {}
        get = mass.get
        total = 0.0
        for weight, dist in components:
            total += weight
            if weight <= 0.0:
                continue
            if len(dist._values) == 1:
                v = dist._values[0]
                mass[v] = get(v, 0.0) + weight
                continue
            for v, p in zip(dist._values, dist._probs, strict=True):
                mass[v] = get(v, 0.0) + weight * p
        if abs(total - 1.0) > PROBABILITY_TOLERANCE:
            raise DistributionError(f"mixture weights sum to {total:.9g}, expected 1")
        return cls._from_mass(mass)

    def or_zero(self, keep: float) -> Distribution:
        """``X`` with probability ``keep``, else 0: a quality an NLE or deadline may void."""
        if keep >= 1.0:
            return self
        if keep <= 0.0:
            return Distribution.point(0.0)
        mass = {v: p * keep for v, p in zip(self._values, self._probs, strict=True)}
        mass[0.0] = mass.get(0.0, 0.0) + (1.0 - keep)
        return Distribution._from_mass(mass)

    @property
    def pairs(self) -> tuple[tuple[float, float], ...]:
        """The (value, probability) pairs, values increasing."""
        return tuple(zip(self._values, self._probs, strict=True))

    @property
    def values(self) -> tuple[float, ...]:
        """The support, increasing."""
        return self._values

    @property
    def probabilities(self) -> tuple[float, ...]:
        """The probability of each value of :attr:`values`."""
        return self._probs

    @property
    def expected(self) -> float:
        """The expected value (computed once)."""
        if self._mean is None:
            self._mean = math.fsum(map(operator.mul, self._values, self._probs))
        return self._mean

    @property
    def min(self) -> float:
        """The smallest possible value."""
        return self._values[0]

    @property
    def max(self) -> float:
        """The largest possible value."""
        return self._values[-1]

    @property
    def is_point(self) -> bool:
        """Whether the distribution has a single value."""
        return len(self._values) == 1

    def probability_at_most(self, bound: float) -> float:
        """``P(X <= bound)``."""
        values = self._values
        if values[-1] <= bound:
            return 1.0
        return math.fsum(self._probs[: bisect_right(values, bound)])

    def probability_positive(self) -> float:
        """``P(X > 0)``: for a quality, the chance the node achieves something."""
        return sum(p for v, p in zip(self._values, self._probs, strict=True) if v > 0.0)

    def __add__(self, other: Distribution | float) -> Distribution:
        """Joint sum of two independent distributions (a convolution), or a shift."""
        if not isinstance(other, Distribution):
            shift = float(other)
            return Distribution._trusted(tuple(v + shift for v in self._values), self._probs)
        if len(other._values) == 1:
            return self + other._values[0]
        if len(self._values) == 1:
            return other + self._values[0]
        if len(self._values) * len(other._values) > _NUMPY_FROM:
            values = np.add.outer(self._values, other._values).ravel()
            probs = np.multiply.outer(self._probs, other._probs).ravel()
            low = self._values[0] + other._values[0]
            high = self._values[-1] + other._values[-1]
            return Distribution._from_arrays(values, probs, low, high)
        mass: dict[float, float] = {}
        get = mass.get
        for va, pa in zip(self._values, self._probs, strict=True):
            for vb, pb in zip(other._values, other._probs, strict=True):
                v = va + vb
                mass[v] = get(v, 0.0) + pa * pb
        return Distribution._from_mass(mass)

    __radd__ = __add__

    def scale(self, factor: float) -> Distribution:
        """Multiply every value by ``factor`` (``factor`` >= 0)."""
        if factor < 0.0:
            raise DistributionError(f"scale factor {factor} is negative")
        if factor == 1.0:
            return self
        if factor == 0.0:
            return Distribution.point(0.0)
        return Distribution._trusted(tuple(v * factor for v in self._values), self._probs)

    def map(self, function: Callable[[float], float]) -> Distribution:
        """Apply ``function`` to every value, merging values that coincide."""
        mass: dict[float, float] = {}
        for v, p in zip(self._values, self._probs, strict=True):
            w = function(v)
            mass[w] = mass.get(w, 0.0) + p
        return Distribution._from_mass(mass)

    def at_least(self, floor: float) -> Distribution:
        """``max(X, floor)``: a start time that cannot be earlier than ``floor``."""
        values = self._values
        if values[0] >= floor:
            return self
        if values[-1] <= floor:
            return Distribution.point(floor)
        cut = bisect_right(values, floor)  # values[:cut] <= floor < values[cut:]
        below = math.fsum(self._probs[:cut])
        return Distribution._trusted((float(floor), *values[cut:]), (below, *self._probs[cut:]))

    def maximum(self, other: Distribution) -> Distribution:
        """``max(X, Y)`` of two independent distributions (CDFs multiply)."""
        return self._order_statistic(other, largest=True)

    def minimum(self, other: Distribution) -> Distribution:
        """``min(X, Y)`` of two independent distributions (survival functions multiply)."""
        return self._order_statistic(other, largest=False)

    def _order_statistic(self, other: Distribution, *, largest: bool) -> Distribution:
        if len(other._values) == 1 and len(self._values) == 1:
            pick = max if largest else min
            return Distribution.point(pick(self._values[0], other._values[0]))
        support = sorted(set(self._values) | set(other._values))
        mass: dict[float, float] = {}
        if largest:
            previous = 0.0
            for v in support:
                joint = self.probability_at_most(v) * other.probability_at_most(v)
                mass[v] = joint - previous
                previous = joint
        else:
            previous = 1.0
            for v in support:
                both_above = (1.0 - self.probability_at_most(v)) * (
                    1.0 - other.probability_at_most(v)
                )
                mass[v] = previous - both_above
                previous = both_above
        return Distribution._from_mass(mass)

    def __iter__(self) -> Iterator[tuple[float, float]]:
        return iter(zip(self._values, self._probs, strict=True))

    def __len__(self) -> int:
        return len(self._values)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Distribution):
            return NotImplemented
        return self._values == other._values and self._probs == other._probs

    def __hash__(self) -> int:
        if self._hash is None:
            self._hash = hash((self._values, self._probs))
        return self._hash

    def __repr__(self) -> str:
        return f"Distribution({list(self.pairs)!r})"

    def isclose(self, other: Distribution, *, tolerance: float = 1e-9) -> bool:
        """Whether both have the same support and probabilities within ``tolerance``."""
        return len(self) == len(other) and all(
            math.isclose(va, vb, rel_tol=tolerance, abs_tol=tolerance)
            and math.isclose(pa, pb, rel_tol=tolerance, abs_tol=tolerance)
            for (va, pa), (vb, pb) in zip(self, other, strict=True)
        )

    # pydantic integration: a distribution is written as a list of [value, probability].
    @classmethod
    def __get_pydantic_core_schema__(
        cls, source: type[object], handler: GetCoreSchemaHandler
    ) -> core_schema.CoreSchema:
        pair_list = core_schema.list_schema(
            core_schema.tuple_schema([core_schema.float_schema(), core_schema.float_schema()])
        )

        def from_pairs(pairs: list[tuple[float, float]]) -> Distribution:
            try:
                return cls(pairs)
            except DistributionError as error:
                raise ValueError(str(error)) from error

        from_list = core_schema.no_info_after_validator_function(from_pairs, pair_list)
        return core_schema.json_or_python_schema(
            json_schema=from_list,
            python_schema=core_schema.union_schema(
                [core_schema.is_instance_schema(cls), from_list]
            ),
            serialization=core_schema.plain_serializer_function_ser_schema(
                lambda d: [list(pair) for pair in d.pairs]
            ),
        )

    @classmethod
    def __get_pydantic_json_schema__(
        cls, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        return {
            "type": "array",
            "items": {"type": "array", "prefixItems": [{"type": "number"}] * 2},
            "description": "[value, probability] pairs; probabilities sum to 1",
        }


def _bin(items: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Reduce sorted pairs to at most MAX_SUPPORT points, keeping each bin's mean."""
    low, high = items[0][0], items[-1][0]
    width = (high - low) / MAX_SUPPORT
    mass = [0.0] * MAX_SUPPORT
    moment = [0.0] * MAX_SUPPORT
    for v, p in items:
        index = min(int((v - low) / width), MAX_SUPPORT - 1)
        mass[index] += p
        moment[index] += v * p
    return [(moment[i] / mass[i], mass[i]) for i in range(MAX_SUPPORT) if mass[i] > 0.0]
