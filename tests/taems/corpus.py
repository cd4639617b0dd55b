"""Named TAEMS cases with known answers, shared by evaluation, io and scheduler tests.

Each :class:`Case` holds a structure (written as TTAEMS text, so the parser is
exercised too), a schedule with its expected quality, cost and finish time, and
schedules a validator must accept or reject. Expected numbers are worked out by
hand in each case's ``why``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import taems

SCENARIOS = Path(__file__).parents[2] / "scenarios"

Schedule = tuple[tuple[str, float], ...]


@dataclass(frozen=True)
class Case:
    """A structure, a schedule and what evaluating it must give."""

    name: str
    text: str
    schedule: Schedule
    quality: float
    cost: float
    finish: float
    why: str
    root: str | None = None
    commitments: tuple[taems.Commitment, ...] = ()
    valid: tuple[Schedule, ...] = ()
    invalid: tuple[Schedule, ...] = field(default=())

    @property
    def structure(self) -> taems.Structure:
        return taems.loads(self.text, file=f"<{self.name}>")


def method(
    label: str,
    q: float,
    d: float,
    c: float = 1.0,
    *,
    agent: str = "A",
    extra: str = "",
) -> str:
    """TTAEMS text of a method with one certain outcome."""
    return (
        f"(spec_method (label {label}) (agent {agent}) {extra}"
        f" (outcomes (default (density 1) (quality_distribution {q} 1)"
        f" (duration_distribution {d} 1) (cost_distribution {c} 1))))\n"
    )


def task(label: str, qaf: str, *children: str, group: bool = True, extra: str = "") -> str:
    """TTAEMS text of a task (a task group by default)."""
    spec = "spec_task_group" if group else "spec_task"
    return (
        f"({spec} (label {label}) (agent A) (subtasks {' '.join(children)}) (qaf {qaf}) {extra})\n"
    )


_CHAIN = (
    task("Root", "q_seq_sum", "First", "Second") + method("First", 2, 3) + method("Second", 4, 2, 2)
)

_ENABLES_ACROSS = (
    task("Root", "q_sum", "Source", "Target")
    + method("Source", 1, 2, agent="A")
    + method("Target", 5, 1, agent="B")
    + "(spec_enables (label e) (from Source) (to Target))\n"
)

_DEADLINE = task("Root", "q_sum", "Late", "Early", extra="(deadline 4)") + (
    method("Early", 3, 2) + method("Late", 5, 3)
)

_RISKY = (
    task("Root", "q_max", "Risky") + "(spec_method (label Risky) (agent A) (outcomes"
    " (good (density 0.75) (quality_distribution 10 1) (duration_distribution 2 1)"
    " (cost_distribution 1 1))"
    " (bad (density 0.25) (quality_distribution 0 1) (duration_distribution 4 1)"
    " (cost_distribution 1 1))))\n"
)


def cases() -> tuple[Case, ...]:
    """Every named case, in a stable order."""
    police = (SCENARIOS / "police.ttaems").read_text()
    help_by_6 = taems.Commitment(
        label="help", task="Help-Remove-Blockage-Team", deadline=6.0, from_agent="Police-B"
    )
    return (
        Case(
            name="police-alone",
            text=police,
            root="Clear-Blockage",
            schedule=(("Move-To-Blockage", 0.0), ("Remove-Blockage-Self", 1.0)),
            quality=7.0,
            cost=11.0,
            finish=11.0,
            why="paper figure 3, schedule 1: 1 + 6 quality, 1 + 10 cost and duration",
            valid=((("Move-To-Blockage", 0.0), ("Remove-Blockage-Self", 1.0)),),
            invalid=(
                (("Move-To-Blockage", 0.0), ("Remove-Blockage-Self", 0.5)),
                (("Help-Remove-Blockage-Team", 0.0),),
            ),
        ),
        Case(
            name="police-team",
            text=police,
            root="Clear-Blockage",
            schedule=(("Move-To-Blockage", 0.0), ("Remove-Blockage-Team", 1.0)),
            commitments=(help_by_6,),
            quality=11.0,
            cost=6.0,
            finish=6.0,
            why="paper figure 3, schedule 2: the committed help enables the team method",
        ),
        Case(
            name="seq-sum-in-order",
            text=_CHAIN,
            schedule=(("First", 0.0), ("Second", 3.0)),
            quality=6.0,
            cost=3.0,
            finish=5.0,
            why="both run in listed order: 2 + 4; cost 1 + 2; 3 + 2 time units",
            valid=((("First", 0.0), ("Second", 3.0)), (("First", 1.0), ("Second", 4.0))),
            invalid=((("First", 0.0), ("Second", 1.0)),),
        ),
        Case(
            name="seq-sum-out-of-order",
            text=_CHAIN,
            schedule=(("Second", 0.0), ("First", 2.0)),
            quality=0.0,
            cost=3.0,
            finish=5.0,
            why="Second runs before First: a seq QAF earns 0, cost and time are still paid",
        ),
        Case(
            name="enables-too-early",
            text=_ENABLES_ACROSS,
            schedule=(("Source", 0.0), ("Target", 1.0)),
            quality=1.0,
            cost=2.0,
            finish=2.0,
            why="Target (agent B) starts at 1, before Source finishes at 2: only Source counts",
            valid=((("Source", 0.0), ("Target", 2.0)),),
            invalid=((("Source", 0.0), ("Target", 1.0)),),
        ),
        Case(
            name="enables-in-time",
            text=_ENABLES_ACROSS,
            schedule=(("Source", 0.0), ("Target", 2.0)),
            quality=6.0,
            cost=2.0,
            finish=3.0,
            why="Target starts when Source finishes: 1 + 5",
        ),
        Case(
            name="inherited-deadline",
            text=_DEADLINE,
            schedule=(("Early", 0.0), ("Late", 2.0)),
            quality=3.0,
            cost=2.0,
            finish=5.0,
            why="Late finishes at 5, after Root's deadline 4: it earns 0",
        ),
        Case(
            name="uncertain-outcome",
            text=_RISKY,
            schedule=(("Risky", 0.0),),
            quality=7.5,
            cost=1.0,
            finish=2.5,
            why="0.75 x 10 quality; finish 0.75 x 2 + 0.25 x 4",
        ),
    )
