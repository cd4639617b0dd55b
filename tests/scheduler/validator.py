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
        if element.finish > deadline + EPSILON:
            found.append(f"{label}: finishes at {element.finish} after its deadline {deadline}")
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
