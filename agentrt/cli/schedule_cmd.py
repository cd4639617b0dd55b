"""``agentrt taems schedule``: rank an agent's schedules for a TAEMS file, draw the best.

    agentrt taems schedule scenarios/police.ttaems --agent Police-A \\
        --criteria quality=0.5,duration=0.4,cost=0.1 --gantt best.png

Criteria come from ``--criteria``, else from the file's ``spec_evaluation_criteria``
for the agent (or the file's only one), else quality alone. ``--commit TASK@DEADLINE``
adds a commitment another agent made on a nonlocal method (the paper's help), so
the effect of a granted request can be seen from the command line; ``--budget
SECONDS`` runs the anytime search on the process's monotonic clock.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from PIL import Image, ImageDraw

import taems
from agentrt.cli import Commands
from scheduler import Criteria, CriteriaError, Schedule, ScheduleResult, schedule

__all__ = ["draw_gantt", "format_table", "register"]


def register(commands: Commands) -> None:
    """Add ``schedule`` to the ``taems`` group."""
    parser = commands.add(
        "schedule",
        _run,
        help="rank an agent's schedules for a TAEMS file (Design-to-Criteria)",
        group="taems",
    )
    parser.add_argument("file", type=Path, help="a .ttaems (or .toml/.json) structure")
    parser.add_argument("--agent", default=None, help="whose task groups to schedule")
    parser.add_argument(
        "--criteria",
        default=None,
        help="weights and bounds, e.g. quality=0.5,duration=0.4,cost=0.1",
    )
    parser.add_argument("--top", type=int, default=10, help="how many schedules to print")
    parser.add_argument(
        "--budget",
        type=float,
        default=None,
        metavar="SECONDS",
        help="anytime search: stop after this long with the best found so far",
    )
    parser.add_argument("--gantt", type=Path, default=None, help="draw the best as a PNG here")
    parser.add_argument(
        "--commit",
        action="append",
        default=[],
        metavar="TASK@DEADLINE",
        help="assume another agent committed to TASK by DEADLINE (repeatable)",
    )


def _run(args: argparse.Namespace) -> int:
    try:
        structure = taems.load(args.file)
    except (OSError, taems.TaemsError) as error:
        print(f"agentrt taems schedule: {error}", file=sys.stderr)
        return 2
    try:
        criteria = _criteria(args.criteria, structure, args.agent)
        commitments = [_commitment(text, args.agent) for text in args.commit]
        result = schedule(
            structure,
            criteria,
            agent=args.agent,
            commitments=commitments,
            budget=args.budget,
            clock=time.monotonic,
        )
    except (CriteriaError, ValueError) as error:
        print(f"agentrt taems schedule: {args.file}: {error}", file=sys.stderr)
        return 2
    print(format_table(result, top=args.top))
    if args.gantt is not None and result.best is not None:
        draw_gantt(result.best, args.gantt, title=f"{args.file.name} {args.agent or ''}".strip())
        print(f"gantt chart of the best schedule: {args.gantt}")
    return 0


def _criteria(text: str | None, structure: taems.Structure, agent: str | None) -> Criteria:
    if text is not None:
        return Criteria.parse(text)
    specs = [c for c in structure.criteria if agent is None or c.agent in ("", agent)]
    if len(specs) == 1:
        spec = specs[0]
        return Criteria(
            quality=spec.quality_weight, duration=spec.duration_weight, cost=spec.cost_weight
        )
    return Criteria()


def _commitment(text: str, agent: str | None) -> taems.Commitment:
    task, sep, deadline = text.rpartition("@")
    if not sep or not task:
        raise ValueError(f"--commit {text!r}: expected TASK@DEADLINE")
    try:
        due = float(deadline)
    except ValueError:
        raise ValueError(f"--commit {text!r}: expected a number after '@'") from None
    return taems.Commitment(
        label=f"cli:{task}", task=task, deadline=due, to_agent=agent or "", received=True
    )


def format_table(result: ScheduleResult, *, top: int) -> str:
    """The ranked schedules as a fixed-width table, best first."""
    rows = [
        f"status: {result.status.name.lower()}, {len(result.ranked)} schedules",
        f"{'rank':>4} {'rating':>7} {'quality':>8} {'cost':>7} {'duration':>8} {'finish':>7}"
        "  methods (start-finish)",
    ]
    for rank, item in enumerate(result.ranked[:top], start=1):
        methods = ", ".join(f"{e.method} {e.start:g}-{e.finish:g}" for e in item.elements)
        rows.append(
            f"{rank:>4} {item.rating:7.3f} {item.quality:8.3f} {item.cost:7.3f}"
            f" {item.duration:8.3f} {item.finish_time:7.3f}  {methods or '(nothing)'}"
        )
    return "\n".join(rows)


_ROW = 28
_LEFT = 220
_WIDTH = 900
_BAR_COLOURS = ((70, 130, 180), (60, 179, 113), (218, 165, 32), (199, 21, 133))


def draw_gantt(best: Schedule, path: Path, *, title: str = "") -> None:
    """Draw ``best`` as a Gantt chart: one row per method, time along the x axis."""
    elements = best.elements
    end = max((e.finish for e in elements), default=1.0) or 1.0
    height = _ROW * (len(elements) + 3)
    image = Image.new("RGB", (_WIDTH, height), "white")
    draw = ImageDraw.Draw(image)
    scale = (_WIDTH - _LEFT - 20) / end
    draw.text((10, 6), f"{title}  quality {best.quality:g}  cost {best.cost:g}", fill="black")
    axis = height - _ROW
    draw.line((_LEFT, axis, _WIDTH - 20, axis), fill="black")
    step = max(1, round(end / 10))
    tick = 0
    while tick <= end:
        x = _LEFT + tick * scale
        draw.line((x, axis, x, axis + 5), fill="black")
        draw.text((x - 4, axis + 7), f"{tick:g}", fill="black")
        tick += step
    for row, element in enumerate(elements, start=1):
        y = row * _ROW + 4
        draw.text((10, y + 6), element.method, fill="black")
        x0 = _LEFT + element.start * scale
        x1 = max(x0 + 1, _LEFT + element.finish * scale)
        colour = _BAR_COLOURS[row % len(_BAR_COLOURS)]
        draw.rectangle((x0, y, x1, y + _ROW - 8), fill=colour, outline="black")
    image.save(path, format="PNG")
