"""An independent schedule validator for the scheduler's tests.

It reads the TAEMS model directly and shares no code with ``scheduler/``, so a
schedule that passes was not merely checked against the scheduler's own view.
"""

from __future__ import annotations

import taems
from scheduler import Schedule

EPSILON = 1e-9
SEQUENTIAL = {taems.Qaf.Q_SEQ_MIN, taems.Qaf.Q_SEQ_MAX, taems.Qaf.Q_SEQ_SUM, taems.Qaf.Q_SEQ_LAST}


def problems(
    structure: taems.Structure, schedule: Schedule, *, agent: str | None, now: float = 0.0
) -> list[str]:
    """Every way ``schedule`` breaks the model's rules; empty when it is valid."""
    found: list[str] = []
    index = structure.index
    seen: set[str] = set()
    spans: dict[str, tuple[float, float]] = {}
    previous_finish = now
    # While every duration so far is certain, the reported (expected) times are the
    # times; after that they are averages, and a method finishing after its deadline
    # in expectation may still make it in some outcomes (it then earns quality with
    # that probability, TAEMS.md section 4). So a miss is then flagged only when even
    # the best case, every duration at its shortest, finishes too late.
    certain = True
    earliest_finish = now
    for element in schedule.elements:
        label = element.method
        method = index.methods.get(label)
        if method is None:
            found.append(f"{label}: not a method")
            continue
        if method.is_nonlocal or (agent is not None and method.agent != agent):
            found.append(f"{label}: not this agent's to run")
        if label in seen:
            found.append(f"{label}: scheduled twice")
        seen.add(label)
        est, deadline = index.window(label)
        if element.start + EPSILON < max(est, now):
            found.append(f"{label}: starts at {element.start} before {max(est, now)}")
        shortest = method.duration.min * _best_speedup(structure, label)
        certain = certain and method.duration.is_point and shortest == method.duration.min
        certain = certain and not _may_lengthen(structure, label)
        earliest_finish = max(earliest_finish, est, now) + shortest
        if certain:
            earliest_finish = element.finish
            if element.finish > deadline + EPSILON:
                found.append(f"{label}: finishes at {element.finish} after its deadline {deadline}")
        elif earliest_finish > deadline + EPSILON:
            found.append(
                f"{label}: finishes at {earliest_finish} at best, after its deadline {deadline}"
            )
        if element.start + EPSILON < previous_finish:
            found.append(f"{label}: starts at {element.start} while another method runs")
        if element.finish + EPSILON < element.start:
            found.append(f"{label}: finishes before it starts")
        previous_finish = max(previous_finish, element.finish)
        spans[label] = (element.start, element.finish)
    for nle in structure.interrelationships:
        if nle.kind is not taems.NleKind.ENABLES:
            continue
        if nle.source in spans and nle.target in spans:
            ready = spans[nle.source][1] + nle.delay.expected
            if spans[nle.target][0] + EPSILON < ready:
                found.append(f"{nle.target}: starts before its enabler {nle.source} is done")
    for node in structure.nodes:
        if isinstance(node, taems.Task) and node.qaf in SEQUENTIAL:
            children = [_span(index, child, spans) for child in node.subtasks]
            ran = [c for c in children if c is not None]
            for before, after in zip(ran, ran[1:], strict=False):
                if after[0] + EPSILON < before[1]:
                    found.append(f"{node.label}: children out of their listed order")
    return found


def _best_speedup(structure: taems.Structure, label: str) -> float:
    """The smallest factor facilitation can apply to ``label``'s duration."""
    factor = 1.0
    for nle in structure.interrelationships:
        if nle.kind is taems.NleKind.FACILITATES and nle.target == label:
            power = nle.duration_power.max if nle.duration_power is not None else 0.0
            factor *= max(0.0, 1.0 - power)
    return factor


def _may_lengthen(structure: taems.Structure, label: str) -> bool:
    """Whether an NLE may stretch ``label``'s duration by an amount that depends on others."""
    lengthening = {taems.NleKind.HINDERS, taems.NleKind.LIMITS}
    return any(
        nle.kind in lengthening and nle.target == label and nle.duration_power is not None
        for nle in structure.interrelationships
    )


def _span(
    index: taems.StructureIndex, label: str, spans: dict[str, tuple[float, float]]
) -> tuple[float, float] | None:
    node = index.nodes[label]
    if isinstance(node, taems.Method):
        return spans.get(label)
    parts = [s for c in node.subtasks if (s := _span(index, c, spans)) is not None]
    if not parts:
        return None
    return min(p[0] for p in parts), max(p[1] for p in parts)
