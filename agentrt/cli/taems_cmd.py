"""``agentrt taems check|show|dot``: validate, print and draw task structures.

Files are TTAEMS text (``.ttaems``/``.taems``), TOML or JSON, chosen by suffix.
A schedule for ``show`` and ``dot`` is either the label of a ``spec_schedule`` in
the file or inline ``METHOD=START,METHOD=START``; ``--commit TASK=DEADLINE`` adds
a deadline commitment (a helper's promise), ``--executed METHOD=START:Q:C:D`` an
observed outcome.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import taems
from taems.dot import to_dot
from taems.io.graphviz import render
from taems.io.structured import load_any

from . import Commands

__all__ = ["register"]


def register(commands: Commands) -> None:
    """Add ``check``, ``show`` and ``dot`` to the ``taems`` group."""
    check = commands.add(
        "check", _check, help="validate a task structure and list every problem", group="taems"
    )
    check.add_argument("file", type=Path, nargs="+", help="TTAEMS, TOML or JSON files")
    show = commands.add("show", _show, help="print a task structure as a tree", group="taems")
    show.add_argument("file", type=Path)
    _schedule_arguments(show)
    dot = commands.add(
        "dot", _dot, help="draw a task structure (SVG/PNG with Graphviz, else DOT)", group="taems"
    )
    dot.add_argument("file", type=Path)
    dot.add_argument("-o", "--output", type=Path, required=True, help="out.svg, out.png or out.dot")
    _schedule_arguments(dot)


def _schedule_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--schedule", help="a spec_schedule label, or METHOD=START,...")
    parser.add_argument(
        "--commit",
        action="append",
        default=[],
        metavar="TASK=DEADLINE",
        help="a deadline commitment on a (nonlocal) task; repeatable",
    )
    parser.add_argument(
        "--executed",
        action="append",
        default=[],
        metavar="METHOD=START:Q:C:D",
        help="a method already run with its observed outcome; repeatable",
    )
    parser.add_argument("--root", help="the node whose quality is the schedule's quality")


def _load(path: Path) -> taems.Structure | None:
    try:
        return load_any(path)
    except OSError as error:
        print(f"{path}: cannot read: {error.strerror or error}", file=sys.stderr)
    except taems.ParseError as error:
        print(f"{error}", file=sys.stderr)
    except taems.StructureError as error:
        for issue in error.issues:
            print(f"{issue if issue.location else f'{path}: {issue}'}", file=sys.stderr)
    return None


def _check(args: argparse.Namespace) -> int:
    failed = 0
    for path in args.file:
        structure = _load(path)
        if structure is None:
            failed += 1
            continue
        index = structure.index
        print(
            f"{path}: ok ({len(structure.nodes)} nodes, {len(index.methods)} methods, "
            f"{len(structure.interrelationships)} interrelationships, "
            f"{len(structure.agents)} agents)"
        )
    return 1 if failed else 0


def _evaluation(structure: taems.Structure, args: argparse.Namespace) -> taems.Evaluation | None:
    """The evaluation the arguments ask for; raises ValueError on a malformed argument."""
    if args.schedule is None and not args.executed:
        return None
    schedule: tuple[tuple[str, float], ...] = ()
    if args.schedule is not None:
        named = {s.label: s for s in structure.schedules}
        if args.schedule in named:
            schedule = named[args.schedule].pairs()
        else:
            schedule = tuple(
                _pair(item, "--schedule METHOD=START")
                for item in args.schedule.split(",")
                if item.strip()
            )
    commitments = []
    for number, item in enumerate(args.commit):
        task, deadline = _pair(item, "--commit TASK=DEADLINE")
        commitments.append(taems.Commitment(label=f"cli-{number}", task=task, deadline=deadline))
    executed = {}
    for item in args.executed:
        method, _, values = item.partition("=")
        parts = values.split(":")
        if len(parts) != 4:
            raise ValueError(f"--executed {item!r}: expected METHOD=START:Q:C:D")
        start, quality, cost, duration = (float(p) for p in parts)
        executed[method] = taems.Observed(start, quality, cost, duration)
    return taems.evaluate(
        structure, schedule, commitments=commitments, executed=executed, root=args.root
    )


def _pair(item: str, form: str) -> tuple[str, float]:
    name, sep, value = item.strip().partition("=")
    try:
        if not sep or not name:
            raise ValueError(item)
        return name, float(value)
    except ValueError:
        raise ValueError(f"{item!r}: expected {form}") from None


def _load_evaluated(
    args: argparse.Namespace, command: str
) -> tuple[taems.Structure, taems.Evaluation | None] | int:
    """The file's structure and the evaluation the arguments ask for, or the exit code."""
    structure = _load(args.file)
    if structure is None:
        return 1
    try:
        return structure, _evaluation(structure, args)
    except (ValueError, taems.TaemsError) as error:
        print(f"agentrt taems {command}: {error}", file=sys.stderr)
        return 2


def _show(args: argparse.Namespace) -> int:
    loaded = _load_evaluated(args, "show")
    if isinstance(loaded, int):
        return loaded
    structure, evaluation = loaded
    for line in _tree(structure, evaluation):
        print(line)
    return 0


def _tree(structure: taems.Structure, evaluation: taems.Evaluation | None) -> list[str]:
    index = structure.index
    lines: list[str] = []

    def describe(node: taems.Task | taems.Method) -> str:
        owner = f" @{node.agent}" if node.agent else ""
        flags = " nonlocal" if node.is_nonlocal else ""
        if isinstance(node, taems.Task):
            kind = "task group" if node.is_group else "task"
            text = f"{node.label} [{kind} {node.qaf.value}{owner}{flags}]"
        else:
            text = (
                f"{node.label} [method{owner}{flags}] Q {_dist(node.quality)} "
                f"C {_dist(node.cost)} D {_dist(node.duration)}"
            )
        for bound, name in ((node.earliest_start_time, "est"), (node.deadline, "deadline")):
            if bound is not None:
                text += f" {name} {bound:g}"
        if evaluation is not None:
            result = evaluation.methods.get(node.label)
            if result is not None:
                text += f"  ran {result.expected_start:g}-{result.expected_finish:g}"
            text += f"  E[Q]={evaluation.node_quality[node.label].expected:g}"
        return text

    def walk(label: str, prefix: str, last: bool, top: bool) -> None:
        node = index.nodes[label]
        branch = "" if top else ("└── " if last else "├── ")
        lines.append(prefix + branch + describe(node))
        if isinstance(node, taems.Task):
            children = node.subtasks
            inner = prefix if top else prefix + ("    " if last else "│   ")
            for i, child in enumerate(children):
                walk(child, inner, i == len(children) - 1, False)

    roots = [n.label for n in structure.nodes if n.label not in index.parents]
    for root in roots:
        walk(root, "", True, True)
    if structure.interrelationships:
        lines.append("interrelationships:")
        for nle in structure.interrelationships:
            lines.append(f"  {nle.label}: {nle.source} {nle.kind.value} {nle.target}")
    for resource in structure.resources:
        kind = "consumable" if resource.consumable else "non-consumable"
        lines.append(f"resource {resource.label} [{kind}] state {resource.state:g}")
    for commitment in structure.commitments:
        due = f" by {commitment.deadline:g}" if commitment.deadline is not None else ""
        lines.append(
            f"commitment {commitment.label}: {commitment.type.value} {commitment.task}{due}"
        )
    if evaluation is not None:
        lines.append(
            f"schedule: E[Q]={evaluation.expected_quality:g} E[C]={evaluation.expected_cost:g} "
            f"E[D]={evaluation.expected_duration:g} finish {evaluation.expected_finish:g}"
        )
    return lines


def _dist(distribution: taems.Distribution) -> str:
    return "[" + " ".join(f"{v:g}:{p:g}" for v, p in distribution) + "]"


def _dot(args: argparse.Namespace) -> int:
    loaded = _load_evaluated(args, "dot")
    if isinstance(loaded, int):
        return loaded
    structure, evaluation = loaded
    text = to_dot(structure, evaluation, title=args.file.name)
    try:
        result = render(text, args.output)
    except OSError as error:
        print(f"agentrt taems dot: cannot write {args.output}: {error}", file=sys.stderr)
        return 1
    print(result.message)
    return 0
