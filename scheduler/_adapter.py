"""Reading a ``taems.Structure`` into the scheduler's :class:`~scheduler._view.View`.

This is the only module that knows the shape of the TAEMS model; the rest of the
scheduler works on the view.

**[agentrt]** choices made here, for one agent's point of view:

* The agent's roots are its task groups (every task group when ``agent`` is
  ``None``). Several roots combine as a ``q_sum``: doing more of them is better.
* A method is *local* when the agent owns it (any owner when ``agent`` is
  ``None``) and it is not marked nonlocal; every other method and every nonlocal
  task is a placeholder whose quality arrives only through a commitment.
* NLE powers, delays and resource amounts are distributions; the heuristic uses
  their expected values (``TAEMS.md`` section 3). An NLE aimed at a task applies
  to every method under it.
"""

from __future__ import annotations

from collections.abc import Iterable

from scheduler._view import (
    Combine,
    Effect,
    EffectView,
    Estimate,
    MethodView,
    ResourceView,
    TaskView,
    View,
)
from taems.distribution import Distribution
from taems.model import Interrelationship, Method, NleKind, Qaf, ResourceModel, Structure, Task

__all__: list[str] = []

ROOT = "<roots>"
"""Label of the synthetic root when an agent has several task groups."""

_QAF: dict[Qaf, tuple[Combine, Estimate, bool]] = {
    Qaf.Q_MIN: (Combine.ALL, Estimate.MIN, False),
    Qaf.Q_MAX: (Combine.ONE, Estimate.MAX, False),
    Qaf.Q_SUM: (Combine.ANY, Estimate.SUM, False),
    Qaf.Q_SUM_ALL: (Combine.ALL, Estimate.SUM, False),
    Qaf.Q_LAST: (Combine.ONE, Estimate.MAX, False),
    Qaf.Q_SEQ_MIN: (Combine.ALL, Estimate.MIN, True),
    Qaf.Q_SEQ_MAX: (Combine.ALL, Estimate.MAX, True),
    Qaf.Q_SEQ_SUM: (Combine.ALL, Estimate.SUM, True),
    Qaf.Q_SEQ_LAST: (Combine.ALL, Estimate.LAST, True),
    Qaf.Q_EXACTLY_ONE: (Combine.ONE, Estimate.MAX, False),
}

_EFFECT: dict[NleKind, Effect] = {
    NleKind.ENABLES: Effect.ENABLES,
    NleKind.DISABLES: Effect.DISABLES,
    NleKind.FACILITATES: Effect.FACILITATES,
    NleKind.HINDERS: Effect.HINDERS,
    NleKind.LIMITS: Effect.LIMITS,
    NleKind.CONSUMES: Effect.CONSUMES,
    NleKind.PRODUCES: Effect.PRODUCES,
}


def roots_of(structure: Structure, agent: str | None) -> list[str]:
    """The task groups ``agent`` tries to achieve, in file order."""
    return [
        node.label
        for node in structure.nodes
        if isinstance(node, Task) and node.is_group and (agent is None or node.agent == agent)
    ]


def view_of(structure: Structure, agent: str | None, extra: Iterable[str] = ()) -> View:
    """The scheduler's view of ``structure`` as ``agent`` sees it.

    ``extra`` names methods to include although no task group of the agent
    reaches them (the tasks of commitments).

    Raises:
        ValueError: ``agent`` owns no task group (nothing to schedule).
    """
    index = structure.index
    roots = roots_of(structure, agent)
    if not roots:
        owner = "the structure" if agent is None else f"agent {agent!r}"
        raise ValueError(f"{owner} has no task group to schedule")
    tasks: dict[str, TaskView] = {}
    methods: dict[str, MethodView] = {}
    counter = 0

    def visit(label: str) -> None:
        nonlocal counter
        if label in tasks or label in methods or label not in index.nodes:
            return
        node = index.nodes[label]
        counter += 1
        est, deadline = index.window(label)
        if isinstance(node, Method):
            methods[label] = _method(node, agent, est, deadline, counter)
            return
        if node.is_nonlocal:
            quality = index.max_quality(label)
            methods[label] = MethodView(
                label, False, quality, quality, 0.0, 0.0, est, deadline, counter
            )
            return
        combine, estimate, sequential = _QAF[node.qaf]
        children = tuple(c for c in node.subtasks if c in index.nodes)
        tasks[label] = TaskView(
            label=label,
            combine=combine,
            estimate=estimate,
            sequential=sequential,
            children=children,
            weights=tuple(index.nodes[c].weighting_factor for c in children),
            order=counter,
        )
        for child in children:
            visit(child)

    for root in roots:
        visit(root)
    # Methods outside the agent's trees still matter when they are NLE ends or committed.
    for nle in structure.interrelationships:
        for label in (nle.source, nle.target):
            if label in index.methods and label not in methods:
                visit(label)
    for label in extra:
        if label in index.methods and label not in methods:
            visit(label)
    root = roots[0]
    if len(roots) > 1:
        root = ROOT
        tasks[ROOT] = TaskView(
            ROOT, Combine.ANY, Estimate.SUM, False, tuple(roots), (1.0,) * len(roots), 0
        )
    effects: list[EffectView] = []
    for nle in structure.interrelationships:
        for target in _targets(structure, nle, methods):
            effects.append(_effect(nle, target))
    resources = {
        r.label: ResourceView(r.label, r.consumable, r.state, r.depleted_at, r.overloaded_at)
        for r in structure.resources
    }
    return View.build(root, tasks, methods, tuple(effects), resources)


def _method(node: Method, agent: str | None, est: float, deadline: float, order: int) -> MethodView:
    local = (agent is None or node.agent == agent) and not node.is_nonlocal
    if not node.outcomes:
        return MethodView(node.label, local, 0.0, 0.0, 0.0, 0.0, est, deadline, order)
    return MethodView(
        label=node.label,
        local=local,
        quality=node.quality.expected,
        max_quality=node.quality.max,
        duration=node.duration.expected,
        cost=node.cost.expected,
        est=est,
        deadline=deadline,
        order=order,
    )


def _targets(
    structure: Structure, nle: Interrelationship, methods: dict[str, MethodView]
) -> list[str]:
    """The methods an NLE acts on: its target, or every method under a target task."""
    if nle.kind in (NleKind.CONSUMES, NleKind.PRODUCES):
        return [nle.target]
    found: list[str] = []
    stack = [nle.target]
    seen: set[str] = set()
    while stack:
        label = stack.pop()
        if label in seen:
            continue
        seen.add(label)
        node = structure.index.nodes.get(label)
        if isinstance(node, Method):
            if label in methods:
                found.append(label)
        elif isinstance(node, Task):
            stack.extend(reversed(node.subtasks))
    return found


def _effect(nle: Interrelationship, target: str) -> EffectView:
    def expected(value: Distribution | None) -> float:
        return value.expected if value is not None else 0.0

    return EffectView(
        kind=_EFFECT[nle.kind],
        source=nle.source,
        target=target,
        quality_power=expected(nle.quality_power),
        duration_power=expected(nle.duration_power),
        cost_power=expected(nle.cost_power),
        amount=expected(nle.amount),
        per_time_unit=nle.model is ResourceModel.PER_TIME_UNIT,
        delay=nle.delay.expected,
    )
