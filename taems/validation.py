"""Structural validation: every inconsistency of a structure, with where it was written.

:func:`validate` never raises; it returns the issues in a stable order (specs in
file order) so ``agentrt taems check`` can print them all at once. It checks:
duplicate labels, unknown children, cycles in the subtask graph, methods without
outcomes, outcome densities not summing to 1, interrelationships naming unknown
nodes or resources (or the wrong kind of spec for their kind), missing powers and
amounts, commitments and schedules naming unknown nodes, and owners that are not
declared agents (only when the file declares any agent).
"""

from __future__ import annotations

from typing import Protocol

from taems._exceptions import Location, StructureIssue
from taems.distribution import PROBABILITY_TOLERANCE
from taems.model import Method, NleKind, Structure, Task

__all__ = ["Locator", "validate"]


class Locator(Protocol):
    """Where specs were written; :class:`taems.io.SourceMap` is the implementation."""

    def locate(
        self, label: str, field_name: str | None = None, *, occurrence: int = 0
    ) -> Location | None:
        """The location of a spec's field (or of the spec), ``None`` if unknown."""
        ...


class _Nowhere:
    """The locator of a structure that was not read from text."""

    def locate(
        self, label: str, field_name: str | None = None, *, occurrence: int = 0
    ) -> Location | None:
        return None


_NODE_EFFECTS = (NleKind.ENABLES, NleKind.DISABLES, NleKind.FACILITATES, NleKind.HINDERS)
_POWERED = (NleKind.FACILITATES, NleKind.HINDERS, NleKind.LIMITS)


def validate(structure: Structure, source: Locator | None = None) -> tuple[StructureIssue, ...]:
    """Check ``structure``; ``source`` (a parse's :class:`taems.io.SourceMap`) adds locations.

    Returns:
        Every issue found, empty when the structure is consistent.
    """
    where: Locator = source if source is not None else _Nowhere()
    issues: list[StructureIssue] = []

    def report(label: str, message: str, field: str | None = None, occurrence: int = 0) -> None:
        location: Location | None = where.locate(label, field, occurrence=occurrence)
        issues.append(StructureIssue(label, message, location))

    nodes: dict[str, Task | Method] = {}
    for node in structure.nodes:
        if node.label in nodes:
            report(node.label, "label used by two nodes", "label", occurrence=1)
        nodes[node.label] = node
    resources = {r.label for r in structure.resources}
    agents = {a.label for a in structure.agents}

    for node in structure.nodes:
        if agents and node.agent and node.agent not in agents:
            report(node.label, f"agent {node.agent!r} is not declared by a spec_agent", "agent")
        if node.weighting_factor < 0.0:
            report(node.label, "weighting_factor must be >= 0", "weighting_factor")
        if isinstance(node, Task):
            if not node.subtasks and not node.is_nonlocal:
                report(node.label, "a task needs at least one subtask", "subtasks")
            for child in node.subtasks:
                if child not in nodes:
                    report(node.label, f"unknown subtask {child!r}", "subtasks")
                elif child == node.label:
                    report(node.label, "a task cannot be its own subtask", "subtasks")
            if len(set(node.subtasks)) != len(node.subtasks):
                report(node.label, "a subtask is listed twice", "subtasks")
        else:
            if not node.outcomes:
                report(node.label, "a method needs at least one outcome", "outcomes")
            else:
                total = sum(o.density for o in node.outcomes)
                if abs(total - 1.0) > PROBABILITY_TOLERANCE:
                    report(
                        node.label,
                        f"outcome densities sum to {total:.9g}, expected 1",
                        "outcomes",
                    )
                labels = [o.label for o in node.outcomes]
                if len(set(labels)) != len(labels):
                    report(node.label, "two outcomes share a label", "outcomes")
    issues.extend(_cycles(structure, nodes, where))

    seen_nles: set[str] = set()
    for nle in structure.interrelationships:
        if nle.label in seen_nles:
            report(nle.label, "label used by two interrelationships", "label", occurrence=1)
        seen_nles.add(nle.label)
        if nle.kind in _NODE_EFFECTS:
            ends = (("from", nle.source, "node"), ("to", nle.target, "node"))
        elif nle.kind is NleKind.LIMITS:
            ends = (("from", nle.source, "resource"), ("to", nle.target, "method"))
        else:
            ends = (("from", nle.source, "method"), ("to", nle.target, "resource"))
        for field, label, wanted in ends:
            ok = {
                "node": label in nodes,
                "method": isinstance(nodes.get(label), Method),
                "resource": label in resources,
            }[wanted]
            if not ok:
                report(nle.label, f"{field} {label!r} is not a known {wanted}", field)
        if nle.source_outcome is not None:
            origin = nodes.get(nle.source)
            if not isinstance(origin, Method) or nle.source_outcome not in {
                o.label for o in origin.outcomes
            }:
                report(
                    nle.label,
                    f"from_outcome {nle.source_outcome!r} is not an outcome of {nle.source!r}",
                    "from_outcome",
                )
        if nle.kind in _POWERED and all(
            p is None for p in (nle.quality_power, nle.duration_power, nle.cost_power)
        ):
            report(nle.label, f"{nle.kind.value} needs a quality, duration or cost power")
        if nle.kind in (NleKind.CONSUMES, NleKind.PRODUCES) and nle.amount is None:
            report(nle.label, f"{nle.kind.value} needs an (amount DIST)")

    for commitment in structure.commitments:
        if commitment.task not in nodes:
            report(commitment.label, f"task {commitment.task!r} is not a known node", "task")
    for schedule in structure.schedules:
        for element in schedule.elements:
            if not isinstance(nodes.get(element.method), Method):
                report(
                    schedule.label,
                    f"schedule element {element.method!r} is not a method",
                    "schedule_elements",
                )
    return tuple(issues)


def _cycles(
    structure: Structure, nodes: dict[str, Task | Method], where: Locator
) -> list[StructureIssue]:
    """One issue per cycle found in the subtask graph (iterative DFS, file order)."""
    issues: list[StructureIssue] = []
    state: dict[str, int] = {}  # 1 on the stack, 2 finished
    for root in structure.nodes:
        if root.label in state:
            continue
        stack: list[tuple[str, int]] = [(root.label, 0)]
        path: list[str] = [root.label]
        state[root.label] = 1
        while stack:
            label, i = stack[-1]
            node = nodes[label]
            children = node.subtasks if isinstance(node, Task) else ()
            if i < len(children):
                stack[-1] = (label, i + 1)
                child = children[i]
                if child not in nodes or child == label:
                    continue
                if state.get(child) == 1:
                    cycle = [*path[path.index(child) :], child]
                    issues.append(
                        StructureIssue(
                            label,
                            "cycle in subtasks: " + " -> ".join(cycle),
                            where.locate(label, "subtasks"),
                        )
                    )
                elif child not in state:
                    state[child] = 1
                    stack.append((child, 0))
                    path.append(child)
            else:
                state[label] = 2
                stack.pop()
                path.pop()
    return issues
