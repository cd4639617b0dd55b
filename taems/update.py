"""Dynamic update: change a structure while an agent runs it, and re-evaluate.

Structures are immutable, so every update returns a new :class:`~taems.Structure`
(sharing the unchanged specs) and checks it with :func:`taems.validate`; a bad
update raises :class:`~taems.StructureError` and leaves the old one in use.
:class:`LiveStructure` bundles a structure with what has been executed so far,
which is what an agent's runtime holds: add a task or method when a new goal
arrives or a helper inserts a requested task, learn an outcome distribution from
experience, mark methods executed with their observed outcome, and evaluate the
rest of the schedule against all of that.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import final

from taems._exceptions import EvaluationError, StructureError, StructureIssue
from taems.distribution import Distribution
from taems.evaluation import Evaluation, Observed, evaluate
from taems.model import Commitment, Interrelationship, Method, Outcome, Structure, Task
from taems.validation import validate

__all__ = [
    "LiveStructure",
    "add_commitment",
    "add_interrelationship",
    "add_node",
    "empirical",
    "learn_outcome",
    "update_outcome",
]


def _checked(structure: Structure) -> Structure:
    issues = validate(structure)
    if issues:
        raise StructureError(issues)
    return structure


def add_node(structure: Structure, node: Task | Method, *, parent: str | None) -> Structure:
    """Add ``node`` (a task or method) under ``parent``, or as a root when ``None``.

    Raises:
        StructureError: the label is taken, the parent is unknown or not a task,
            or the node's own references do not resolve.
    """
    nodes: list[Task | Method] = list(structure.nodes)
    if parent is not None:
        index = next((i for i, n in enumerate(nodes) if n.label == parent), None)
        target = nodes[index] if index is not None else None
        if index is None or not isinstance(target, Task):
            raise StructureError((StructureIssue(node.label, f"parent {parent!r} is not a task"),))
        nodes[index] = target.model_copy(update={"subtasks": (*target.subtasks, node.label)})
        if parent not in node.supertasks:
            node = node.model_copy(update={"supertasks": (*node.supertasks, parent)})
    nodes.append(node)
    return _checked(structure.model_copy(update={"nodes": tuple(nodes)}))


def add_interrelationship(structure: Structure, nle: Interrelationship) -> Structure:
    """Add an NLE or resource effect.

    Raises:
        StructureError: it names unknown specs or lacks its powers/amount.
    """
    updated = (*structure.interrelationships, nle)
    return _checked(structure.model_copy(update={"interrelationships": updated}))


def add_commitment(structure: Structure, commitment: Commitment) -> Structure:
    """Record a commitment in the structure (so every later evaluation sees it).

    Raises:
        StructureError: it names an unknown task.
    """
    updated = (*structure.commitments, commitment)
    return _checked(structure.model_copy(update={"commitments": updated}))


def update_outcome(
    structure: Structure,
    method: str,
    outcome: str,
    *,
    quality: Distribution | None = None,
    duration: Distribution | None = None,
    cost: Distribution | None = None,
) -> Structure:
    """Replace one outcome's distributions (those given); the rest stay.

    Raises:
        StructureError: no such method or outcome.
    """
    changes = {
        key: value
        for key, value in (("quality", quality), ("duration", duration), ("cost", cost))
        if value is not None
    }

    def change(o: Outcome) -> Outcome:
        return o.model_copy(update=changes) if o.label == outcome else o

    return _replace_method(structure, method, outcome, change)


def learn_outcome(
    structure: Structure,
    method: str,
    *,
    outcome: str | None = None,
    quality: Sequence[float] = (),
    duration: Sequence[float] = (),
    cost: Sequence[float] = (),
) -> Structure:
    """Replace distributions by the empirical ones of observed samples.

    This is how an agent learns, say, that a road takes 7 time units to clear
    rather than the 5 it was told: pass the observed durations. Empty sample
    lists leave that distribution unchanged. ``outcome`` defaults to the
    method's only outcome.

    Raises:
        StructureError: no such method, or ``outcome`` omitted for a method with
            several outcomes.
    """
    node = structure.index.methods.get(method)
    if outcome is None:
        if node is None or len(node.outcomes) != 1:
            raise StructureError(
                (StructureIssue(method, "name the outcome: the method has no single outcome"),)
            )
        outcome = node.outcomes[0].label
    return update_outcome(
        structure,
        method,
        outcome,
        quality=empirical(quality) if quality else None,
        duration=empirical(duration) if duration else None,
        cost=empirical(cost) if cost else None,
    )


def empirical(samples: Iterable[float]) -> Distribution:
    """The empirical distribution of ``samples`` (each distinct value by its frequency).

    Raises:
        DistributionError: no samples.
    """
    counts = Counter(float(s) for s in samples)
    total = sum(counts.values())
    return Distribution((v, n / total) for v, n in counts.items())


def _replace_method(
    structure: Structure, method: str, outcome: str, change: Callable[[Outcome], Outcome]
) -> Structure:
    nodes = list(structure.nodes)
    for i, node in enumerate(nodes):
        if node.label == method and isinstance(node, Method):
            if outcome not in {o.label for o in node.outcomes}:
                issue = StructureIssue(method, f"no outcome {outcome!r}")
                raise StructureError((issue,))
            outcomes = tuple(change(o) for o in node.outcomes)
            nodes[i] = node.model_copy(update={"outcomes": outcomes})  # marginals recomputed
            return _checked(structure.model_copy(update={"nodes": tuple(nodes)}))
    raise StructureError((StructureIssue(method, "not a method"),))


@final
@dataclass(frozen=True, eq=False)
class LiveStructure:
    """A structure together with what has run so far: an agent's runtime view.

    Every method returns a new ``LiveStructure``; the agent keeps the newest.

    Attributes:
        structure: The task structure, including added tasks and learned outcomes.
        executed: Methods already run, with their observed outcome.
    """

    structure: Structure
    executed: Mapping[str, Observed] = field(default_factory=lambda: MappingProxyType({}))

    def add_node(self, node: Task | Method, *, parent: str | None) -> LiveStructure:
        """See :func:`add_node`."""
        return LiveStructure(add_node(self.structure, node, parent=parent), self.executed)

    def add_interrelationship(self, nle: Interrelationship) -> LiveStructure:
        """See :func:`add_interrelationship`."""
        return LiveStructure(add_interrelationship(self.structure, nle), self.executed)

    def add_commitment(self, commitment: Commitment) -> LiveStructure:
        """See :func:`add_commitment`."""
        return LiveStructure(add_commitment(self.structure, commitment), self.executed)

    def learn_outcome(
        self,
        method: str,
        *,
        outcome: str | None = None,
        quality: Sequence[float] = (),
        duration: Sequence[float] = (),
        cost: Sequence[float] = (),
    ) -> LiveStructure:
        """See :func:`learn_outcome`."""
        learned = learn_outcome(
            self.structure, method, outcome=outcome, quality=quality, duration=duration, cost=cost
        )
        return LiveStructure(learned, self.executed)

    def mark_executed(self, method: str, observed: Observed) -> LiveStructure:
        """Record that ``method`` ran with ``observed`` outcome.

        Raises:
            EvaluationError: ``method`` is not a method of the structure.
        """
        if method not in self.structure.index.methods:
            raise EvaluationError(f"{method!r} is not a method")
        executed = dict(self.executed)
        executed[method] = observed
        return LiveStructure(self.structure, MappingProxyType(executed))

    def evaluate(
        self,
        schedule: Iterable[tuple[str, float]],
        *,
        commitments: Sequence[Commitment] = (),
        root: str | None = None,
    ) -> Evaluation:
        """Evaluate the remaining ``schedule`` given what has already run."""
        return evaluate(
            self.structure, schedule, commitments=commitments, executed=self.executed, root=root
        )
