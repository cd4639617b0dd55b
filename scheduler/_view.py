"""The scheduler's flat, read-only view of one agent's TAEMS structure.

The heuristic reads the same facts many times (a method's expected duration, the
NLEs into a method, a task's children) so it works on this index instead of
walking the model. The view holds only *inputs* read off the model (expected
values of each method's own outcomes, composed EST and deadline, NLE powers);
quality, cost and duration of a schedule always come from ``taems.evaluate``.

Invariants: labels are unique; ``order`` numbers follow a depth-first walk of
the structure from the root in the listed order of subtasks, so every tie-break
that uses them is deterministic; deadlines are ``math.inf`` when none applies.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field

__all__: list[str] = []


class Combine(enum.Enum):
    """How a task combines its children's alternatives (``TAEMS.md`` section 6 step 1)."""

    ALL = enum.auto()  # q_min, q_sum_all, q_seq_*: cross product
    ONE = enum.auto()  # q_max, q_exactly_one, q_last: union
    ANY = enum.auto()  # q_sum: any non-empty combination


class Estimate(enum.Enum):
    """How a task's estimated quality follows from its children's (focusing only)."""

    MIN = enum.auto()
    MAX = enum.auto()
    SUM = enum.auto()
    LAST = enum.auto()


class Effect(enum.Enum):
    """The kinds of non-local effect the heuristic reasons about."""

    ENABLES = enum.auto()
    DISABLES = enum.auto()
    FACILITATES = enum.auto()
    HINDERS = enum.auto()
    LIMITS = enum.auto()
    CONSUMES = enum.auto()
    PRODUCES = enum.auto()


@dataclass(frozen=True, slots=True)
class MethodView:
    """A method's expected inputs (from its own outcomes, before any NLE)."""

    label: str
    local: bool
    quality: float
    max_quality: float
    duration: float
    cost: float
    est: float
    deadline: float
    order: int


@dataclass(frozen=True, slots=True)
class TaskView:
    """A task: how its children combine, and their weighting factors."""

    label: str
    combine: Combine
    estimate: Estimate
    sequential: bool
    children: tuple[str, ...]
    weights: tuple[float, ...]
    order: int


@dataclass(frozen=True, slots=True)
class EffectView:
    """One NLE (or resource link) with expected powers, amount and delay."""

    kind: Effect
    source: str
    target: str
    quality_power: float = 0.0
    duration_power: float = 0.0
    cost_power: float = 0.0
    amount: float = 0.0
    per_time_unit: bool = True
    delay: float = 0.0


@dataclass(frozen=True, slots=True)
class ResourceView:
    """A resource's bounds and initial state."""

    label: str
    consumable: bool
    state: float
    depleted_at: float
    overloaded_at: float

    def out_of_bounds(self, level: float) -> bool:
        """Whether ``level`` makes the resource's ``limits`` NLEs active."""
        return level < self.depleted_at or level > self.overloaded_at


@dataclass(frozen=True, slots=True)
class View:
    """The whole structure as the scheduler sees it, with lookup indexes."""

    root: str
    tasks: Mapping[str, TaskView]
    methods: Mapping[str, MethodView]
    effects: tuple[EffectView, ...]
    resources: Mapping[str, ResourceView]
    into: Mapping[str, tuple[EffectView, ...]] = field(default_factory=dict)
    out_of: Mapping[str, tuple[EffectView, ...]] = field(default_factory=dict)

    @classmethod
    def build(
        cls,
        root: str,
        tasks: Mapping[str, TaskView],
        methods: Mapping[str, MethodView],
        effects: tuple[EffectView, ...],
        resources: Mapping[str, ResourceView],
    ) -> View:
        """Assemble a view and its indexes of effects by target and by source."""
        into: dict[str, list[EffectView]] = {}
        out_of: dict[str, list[EffectView]] = {}
        for effect in effects:
            into.setdefault(effect.target, []).append(effect)
            out_of.setdefault(effect.source, []).append(effect)
        return cls(
            root=root,
            tasks=tasks,
            methods=methods,
            effects=effects,
            resources=resources,
            into={k: tuple(v) for k, v in into.items()},
            out_of={k: tuple(v) for k, v in out_of.items()},
        )

    def effects_into(self, label: str, kind: Effect) -> tuple[EffectView, ...]:
        """The effects of ``kind`` whose target is ``label``, in declaration order."""
        return tuple(e for e in self.into.get(label, ()) if e.kind is kind)

    def effects_out_of(self, label: str, kind: Effect) -> tuple[EffectView, ...]:
        """The effects of ``kind`` whose source is ``label``, in declaration order."""
        return tuple(e for e in self.out_of.get(label, ()) if e.kind is kind)
