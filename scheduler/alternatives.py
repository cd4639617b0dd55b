"""Alternatives bottom-up, with criteria-directed focusing (DTC steps 1 and 2).

An *alternative* for a node is a set of methods whose execution gives the node
quality, with rough expected quality, cost and duration used only to decide
which alternatives to keep. The estimates ignore ordering (duration is the sum
of the local methods' expected durations, as one agent does them one after the
other); the schedules built from the survivors are evaluated exactly by
``taems.evaluate``.

Focusing keeps the best ``focus`` alternatives at every node, and while a task
combines its children one child at a time (cross products and "any
combination"), so the work is polynomial: O(children × focus²) combinations per
task instead of the exponential product.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

from scheduler._view import Combine, Effect, Estimate, View
from scheduler.criteria import Criteria
from scheduler.rating import Metrics, rate

__all__ = ["Alternative", "alternatives"]


@dataclass(frozen=True, slots=True)
class Alternative:
    """A set of methods and its rough expected quality, cost and duration.

    Invariant: ``cost`` and ``duration`` are the sums over the *local* methods in
    ``methods`` (each counted once); nonlocal ones cost this agent nothing.
    """

    methods: frozenset[str]
    quality: float
    cost: float
    duration: float

    def metrics(self) -> Metrics:
        """The estimate as a rateable value."""
        return Metrics(quality=self.quality, cost=self.cost, duration=self.duration)


Available = Callable[[str], bool]
"""Whether a nonlocal method's quality will arrive (a commitment covers it)."""


def alternatives(
    view: View,
    criteria: Criteria,
    *,
    focus: int,
    available: Available,
    done: Mapping[str, float],
    keep_all: bool = False,
) -> dict[str, list[Alternative]]:
    """Alternatives for the root of ``view`` and the nodes under it, by ``criteria``.

    Args:
        view: The structure.
        criteria: Ranks alternatives when focusing.
        focus: How many alternatives each node keeps (>= 1).
        available: Says which nonlocal methods will have quality (committed).
        done: Methods already executed, with their observed quality: they are
            in every alternative that uses them at no further cost or duration.
        keep_all: Keep every alternative (the exhaustive scheduler); ``focus``
            is then ignored.

    Returns:
        For the root and every node under it, its alternatives, best first; a
        node with none cannot earn quality.
    """
    builder = _Builder(view, criteria, focus, available, done, keep_all)
    builder.node(view.root)
    return builder.memo


class _Builder:
    def __init__(
        self,
        view: View,
        criteria: Criteria,
        focus: int,
        available: Available,
        done: Mapping[str, float],
        keep_all: bool,
    ) -> None:
        self.view = view
        self.criteria = criteria
        self.focus = focus
        self.available = available
        self.done = done
        self.keep_all = keep_all
        self.memo: dict[str, list[Alternative]] = {}

    def node(self, label: str) -> list[Alternative]:
        if label in self.memo:
            return self.memo[label]
        if label in self.view.methods:
            result = self._method(label)
        else:
            result = self._task(label)
        self.memo[label] = result
        return result

    def _cost(self, label: str) -> tuple[float, float]:
        method = self.view.methods[label]
        if not method.local or label in self.done:
            return 0.0, 0.0
        return method.cost, method.duration

    def _method(self, label: str) -> list[Alternative]:
        method = self.view.methods[label]
        if label in self.done:
            return [Alternative(frozenset([label]), self.done[label], 0.0, 0.0)]
        if not method.local and not self.available(label):
            return []
        # The method and, transitively, the local methods that enable it.
        members = {label}
        stack = [label]
        while stack:
            for effect in self.view.effects_into(stack.pop(), Effect.ENABLES):
                source = effect.source
                if source in members or source not in self.view.methods:
                    continue
                enabler = self.view.methods[source]
                if source in self.done:
                    if self.done[source] <= 0:
                        return []
                    continue
                if not enabler.local:
                    if not self.available(source):
                        return []  # it can never be enabled: running it only costs
                    continue
                members.add(source)
                stack.append(source)
        cost = duration = 0.0
        for member in members:
            c, d = self._cost(member)
            cost += c
            duration += d
        return [Alternative(frozenset(members), method.quality, cost, duration)]

    def _task(self, label: str) -> list[Alternative]:
        task = self.view.tasks[label]
        children = [
            [_weighted(a, w) for a in self.node(child)]
            for child, w in zip(task.children, task.weights, strict=True)
        ]
        if task.combine is Combine.ONE:
            pool = [a for alts in children for a in alts]
            return self._keep(pool)
        acc: list[Alternative] | None = None
        how = task.estimate
        for alts in children:
            if task.combine is Combine.ALL:
                if not alts:
                    return []
                acc = alts if acc is None else [self._join(a, b, how) for a in acc for b in alts]
            elif acc is None:  # ANY: each child may be left out
                acc = list(alts)
            else:
                acc = acc + alts + [self._join(a, b, how) for a in acc for b in alts]
            acc = self._keep(acc)
        return acc or []

    def _join(self, a: Alternative, b: Alternative, estimate: Estimate) -> Alternative:
        shared = a.methods & b.methods
        cost = a.cost + b.cost
        duration = a.duration + b.duration
        for label in shared:
            c, d = self._cost(label)
            cost -= c
            duration -= d
        if estimate is Estimate.MIN:
            quality = min(a.quality, b.quality)
        elif estimate is Estimate.MAX:
            quality = max(a.quality, b.quality)
        elif estimate is Estimate.SUM:
            quality = a.quality + b.quality
        else:  # LAST: the later child's quality
            quality = b.quality
        return Alternative(a.methods | b.methods, quality, cost, duration)

    def _keep(self, pool: Iterable[Alternative]) -> list[Alternative]:
        unique: dict[frozenset[str], Alternative] = {}
        for alt in pool:
            seen = unique.get(alt.methods)
            if seen is None or alt.quality > seen.quality:
                unique[alt.methods] = alt
        kept = list(unique.values())
        if self.keep_all or len(kept) <= 1:
            return kept
        ratings = rate([a.metrics() for a in kept], self.criteria)
        # Stable sort: ties keep generation order, which follows the structure.
        ranked = sorted(range(len(kept)), key=lambda i: -ratings[i])
        return [kept[i] for i in ranked[: self.focus]]


def _weighted(alt: Alternative, weight: float) -> Alternative:
    if weight == 1.0:
        return alt
    return Alternative(alt.methods, alt.quality * weight, alt.cost, alt.duration)
