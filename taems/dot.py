"""The task-structure visualiser of the paper's figure 3, as Graphviz DOT.

:func:`to_dot` is pure: each agent's nodes in a cluster, tasks with their QAF,
methods with their Q/C/D distributions written as the paper does
(``D:[5.0, 1.0]``: value, probability, ...), subtask edges, and NLEs as dashed
labelled arrows. Given an :class:`~taems.Evaluation` it adds what ran when and with
what outcome (filled methods, start-finish, expected quality) and a summary of the
schedule's quality, cost and duration.

Drawing the text is the job of :func:`taems.io.graphviz.render`, the adapter to the
``dot`` program, so this module stays pure.
"""

from __future__ import annotations

from taems.distribution import Distribution
from taems.evaluation import Evaluation
from taems.model import Method, NleKind, Structure, Task

__all__ = ["to_dot"]

_NLE_COLOURS = {
    NleKind.ENABLES: "darkgreen",
    NleKind.DISABLES: "red3",
    NleKind.FACILITATES: "blue",
    NleKind.HINDERS: "darkorange",
    NleKind.LIMITS: "purple",
    NleKind.CONSUMES: "gray40",
    NleKind.PRODUCES: "gray40",
}


def to_dot(structure: Structure, evaluation: Evaluation | None = None, *, title: str = "") -> str:
    """DOT text for ``structure``, annotated with ``evaluation`` when given."""
    lines = [
        "digraph taems {",
        "  rankdir=TB;",
        '  node [fontname="Helvetica", fontsize=10];',
        '  edge [fontname="Helvetica", fontsize=9];',
    ]
    if title:
        lines.append(f'  label="{_escape(title)}"; labelloc=t;')
    by_agent: dict[str, list[str]] = {}
    for node in structure.nodes:
        by_agent.setdefault(node.agent, []).append(_node(node, evaluation))
    for resource in structure.resources:
        kind = "consumable" if resource.consumable else "non-consumable"
        text = f"{resource.label}\n{kind} state {resource.state:g}"
        by_agent.setdefault(resource.agent, []).append(
            f'  "{_escape(resource.label)}" [shape=cylinder, label="{_escape(text)}"];'
        )
    for number, (agent, specs) in enumerate(by_agent.items()):
        if agent:
            lines.append(f"  subgraph cluster_{number} {{")
            lines.append(f'    label="{_escape(agent)}"; style=rounded; color=gray60;')
            lines.extend("  " + spec for spec in specs)
            lines.append("  }")
        else:
            lines.extend(specs)
    for node in structure.nodes:
        if isinstance(node, Task):
            for child in node.subtasks:
                lines.append(f'  "{_escape(node.label)}" -> "{_escape(child)}";')
    for nle in structure.interrelationships:
        colour = _NLE_COLOURS[nle.kind]
        label = nle.kind.value
        if evaluation is not None:
            result = evaluation.methods.get(nle.target)
            if result is not None and nle.label in result.active:
                label += " (active)"
        lines.append(
            f'  "{_escape(nle.source)}" -> "{_escape(nle.target)}" [style=dashed, '
            f'color={colour}, fontcolor={colour}, label="{_escape(label)}", constraint=false];'
        )
    if evaluation is not None:
        lines.append(_summary(evaluation))
    lines.append("}")
    return "\n".join(lines) + "\n"


def _node(node: Task | Method, evaluation: Evaluation | None) -> str:
    style = ["dashed"] if node.is_nonlocal else []
    if isinstance(node, Task):
        text = f"{node.label}\n{node.qaf.value}"
        if evaluation is not None:
            text += f"\nE[Q]={evaluation.node_quality[node.label].expected:g}"
        shape = "box"
        style.append("rounded")
        if node.is_group:
            style.append("bold")
        attributes = ""
    else:
        text = (
            f"{node.label}\nQ:{_dist(node.quality)}\nC:{_dist(node.cost)}\nD:{_dist(node.duration)}"
        )
        shape = "ellipse"
        attributes = ""
        result = evaluation.methods.get(node.label) if evaluation is not None else None
        if result is not None:
            earned = result.quality.expected
            text += (
                f"\nran {result.expected_start:g}-{result.expected_finish:g}"
                f"{' (observed)' if result.observed else ''}"
                f"\nQ={earned:g} C={result.cost.expected:g} D={result.duration.expected:g}"
            )
            style.append("filled")
            attributes = f', fillcolor="{"palegreen" if earned > 0 else "mistyrose"}"'
    for bound, name in ((node.earliest_start_time, "EST"), (node.deadline, "DL")):
        if bound is not None:
            text += f"\n{name} {bound:g}"
    style_text = f', style="{",".join(style)}"' if style else ""
    return (
        f'  "{_escape(node.label)}" [shape={shape}{style_text}{attributes}, '
        f'label="{_escape(text)}"];'
    )


def _summary(evaluation: Evaluation) -> str:
    rows = [
        f"{label}: {result.expected_start:g}-{result.expected_finish:g}"
        for label, result in evaluation.methods.items()
    ]
    rows.append(
        f"Quality {evaluation.expected_quality:g}  Cost {evaluation.expected_cost:g}"
        f"  Duration {evaluation.expected_duration:g}  Finish {evaluation.expected_finish:g}"
    )
    text = "Schedule\n" + "\n".join(rows)
    return f'  "__schedule__" [shape=note, label="{_escape(text)}"];'


def _dist(distribution: Distribution) -> str:
    return "[" + ", ".join(f"{v!r}, {p!r}" for v, p in distribution) + "]"


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
