"""The TAEMS model: immutable, typed values for every spec of a task structure.

Every class is a frozen pydantic model with ``extra="forbid"``, so a structure read
from TOML or JSON with a misspelt field is an error, and a structure can be hashed,
compared and shared between coroutines without copying. A :class:`Structure` is the
whole file: nodes (task groups, tasks, methods), interrelationships, resources,
agents, commitments, schedules, criteria and attributes, each in file order.

References between specs are labels (strings). :func:`taems.validate` checks that
they resolve; :attr:`Structure.index` gives constant-time lookup for the
evaluator and the scheduler.

Relations, following ``../shared/TAEMS.md`` section 1: parentage comes from
``subtasks`` only (``supertasks`` is informational and kept for round trips); a
node's effective deadline is the minimum over itself and all its ancestors, its
effective earliest start the maximum (arrival times count as earliest starts
**[agentrt]**: work cannot start before its task is known).
"""

from __future__ import annotations

from collections.abc import Mapping
from enum import StrEnum
from functools import cached_property
from typing import Annotated, Literal, final

from pydantic import BaseModel, ConfigDict, Field

from taems.distribution import Distribution

__all__ = [
    "Agent",
    "Attributes",
    "Commitment",
    "CommitmentType",
    "EvaluationCriteria",
    "Interrelationship",
    "Method",
    "Node",
    "NleKind",
    "Outcome",
    "Qaf",
    "Resource",
    "ResourceModel",
    "ScheduleElement",
    "ScheduleSpec",
    "Structure",
    "StructureIndex",
    "Task",
]

_FROZEN = ConfigDict(frozen=True, extra="forbid")

ZERO = Distribution.point(0.0)


class Qaf(StrEnum):
    """The ten quality accumulation functions (``../shared/TAEMS.md`` section 2)."""

    Q_MIN = "q_min"
    Q_MAX = "q_max"
    Q_SUM = "q_sum"
    Q_SUM_ALL = "q_sum_all"
    Q_LAST = "q_last"
    Q_SEQ_MIN = "q_seq_min"
    Q_SEQ_MAX = "q_seq_max"
    Q_SEQ_SUM = "q_seq_sum"
    Q_SEQ_LAST = "q_seq_last"
    Q_EXACTLY_ONE = "q_exactly_one"


class NleKind(StrEnum):
    """Interrelationship kinds; the value is the TTAEMS spec name without ``spec_``."""

    ENABLES = "enables"
    DISABLES = "disables"
    FACILITATES = "facilitates"
    HINDERS = "hinders"
    LIMITS = "limits"
    CONSUMES = "consumes"
    PRODUCES = "produces"


class ResourceModel(StrEnum):
    """How a consumes/produces amount relates to the method's duration."""

    PER_TIME_UNIT = "per_time_unit"
    DURATION_INDEPENDENT = "duration_independent"


class CommitmentType(StrEnum):
    """GPGP commitment types (``../shared/TAEMS.md`` section 7)."""

    DO = "do"
    DONT = "dont"
    DEADLINE = "deadline"
    EARLIEST_START_TIME = "earliest_start_time"
    EST_AND_DL_AND_DO = "est_and_dl_and_do"


@final
class Agent(BaseModel):
    """An agent that owns nodes, NLEs and resources."""

    model_config = _FROZEN
    label: str


@final
class Outcome(BaseModel):
    """One possible result of executing a method.

    Attributes:
        label: The outcome's name (``default`` when a file gives one outcome).
        density: The probability of this outcome; a method's densities sum to 1.
        quality: Quality distribution given this outcome.
        duration: Duration distribution (time units) given this outcome.
        cost: Cost distribution given this outcome.
    """

    model_config = _FROZEN
    label: str
    density: float = Field(ge=0.0, le=1.0)
    quality: Distribution = ZERO
    duration: Distribution = ZERO
    cost: Distribution = ZERO


@final
class Task(BaseModel):
    """An abstract goal whose quality its QAF computes from its subtasks.

    A task group (``spec_task_group``) is a task with ``is_group`` set: a root the
    agent tries to achieve. ``is_nonlocal`` marks a placeholder for another agent's
    work, whose quality arrives through a commitment.
    """

    model_config = _FROZEN
    kind: Literal["task"] = "task"
    label: str
    agent: str = ""
    is_group: bool = False
    subtasks: tuple[str, ...] = ()
    supertasks: tuple[str, ...] = ()
    qaf: Qaf = Qaf.Q_SUM
    arrival_time: float | None = None
    earliest_start_time: float | None = None
    deadline: float | None = None
    weighting_factor: float = 1.0
    is_nonlocal: bool = False


@final
class Method(BaseModel):
    """An executable leaf; ``outcomes`` are mutually exclusive with densities summing to 1."""

    model_config = _FROZEN
    kind: Literal["method"] = "method"
    label: str
    agent: str = ""
    supertasks: tuple[str, ...] = ()
    outcomes: tuple[Outcome, ...] = ()
    arrival_time: float | None = None
    earliest_start_time: float | None = None
    deadline: float | None = None
    weighting_factor: float = 1.0
    is_nonlocal: bool = False

    def model_copy(
        self, *, update: Mapping[str, object] | None = None, deep: bool = False
    ) -> Method:
        """A copy with ``update`` applied; cached marginals are recomputed for it."""
        copy = super().model_copy(update=update, deep=deep)
        _drop_cached(copy, ("quality", "duration", "cost"))
        return copy

    @cached_property
    def quality(self) -> Distribution:
        """The marginal quality distribution over all outcomes, before any effect."""
        return Distribution.mixture((o.density, o.quality) for o in self.outcomes)

    @cached_property
    def duration(self) -> Distribution:
        """The marginal duration distribution over all outcomes, before any effect."""
        return Distribution.mixture((o.density, o.duration) for o in self.outcomes)

    @cached_property
    def cost(self) -> Distribution:
        """The marginal cost distribution over all outcomes, before any effect."""
        return Distribution.mixture((o.density, o.cost) for o in self.outcomes)


def _drop_cached(model: BaseModel, names: tuple[str, ...]) -> None:
    """Forget ``cached_property`` values that ``model_copy`` copied from the original."""
    for name in names:
        model.__dict__.pop(name, None)


Node = Annotated[Task | Method, Field(discriminator="kind")]
"""A node of the task graph: a task (or task group) or a method."""


@final
class Interrelationship(BaseModel):
    """A non-local effect or resource effect between two specs.

    For enables/disables/facilitates/hinders ``source`` and ``target`` are nodes;
    for limits the source is a resource and the target a method; for
    consumes/produces the source is a method and the target a resource.
    ``delay`` postpones activation after the source first has quality. The powers
    apply to facilitates, hinders and limits; ``amount`` and ``model`` to
    consumes and produces.
    """

    model_config = _FROZEN
    kind: NleKind
    label: str
    agent: str = ""
    source: str
    target: str
    source_outcome: str | None = None
    delay: Distribution = ZERO
    quality_power: Distribution | None = None
    duration_power: Distribution | None = None
    cost_power: Distribution | None = None
    amount: Distribution | None = None
    model: ResourceModel = ResourceModel.PER_TIME_UNIT


@final
class Resource(BaseModel):
    """A resource level, out of bounds below ``depleted_at`` or above ``overloaded_at``.

    A consumable resource changes only by consumes/produces; a non-consumable one
    is reduced while a consuming method runs and restored when it ends.
    """

    model_config = _FROZEN
    label: str
    agent: str = ""
    consumable: bool
    state: float
    depleted_at: float = 0.0
    overloaded_at: float = float("inf")


@final
class Commitment(BaseModel):
    """A promise about a task: quality by a deadline, doing it, not doing it, ...

    ``received`` marks a ``spec_nonlocal_commitment``: one another agent made to us.
    Importance: -1 a what-if, 0 given, 1 hard.
    """

    model_config = _FROZEN
    label: str
    type: CommitmentType = CommitmentType.DEADLINE
    from_agent: str = ""
    to_agent: str = ""
    task: str
    importance: float = 0.0
    minimum_quality: float = 0.0
    earliest_start_time: float | None = None
    deadline: float | None = None
    received: bool = False


@final
class ScheduleElement(BaseModel):
    """One method of a written schedule and its start time."""

    model_config = _FROZEN
    method: str
    start: float


@final
class ScheduleSpec(BaseModel):
    """A schedule written in a file (``spec_schedule``)."""

    model_config = _FROZEN
    label: str
    agent: str = ""
    elements: tuple[ScheduleElement, ...] = ()

    def pairs(self) -> tuple[tuple[str, float], ...]:
        """The schedule in the form :func:`taems.evaluate` takes."""
        return tuple((e.method, e.start) for e in self.elements)


@final
class EvaluationCriteria(BaseModel):
    """The goodness weights a scheduler rates schedules with."""

    model_config = _FROZEN
    label: str
    agent: str = ""
    quality_weight: float = 1.0
    cost_weight: float = 0.0
    duration_weight: float = 0.0


@final
class Attributes(BaseModel):
    """Free-form name/value attributes attached to a spec by label (``spec_attributes``)."""

    model_config = _FROZEN
    label: str
    values: tuple[tuple[str, str | float], ...] = ()


@final
class Structure(BaseModel):
    """A whole task structure: every spec of a TTAEMS file, in file order.

    Building one does not check references (so :func:`taems.validate` can report
    every problem at once); :func:`taems.loads` validates before returning.
    """

    model_config = _FROZEN
    agents: tuple[Agent, ...] = ()
    nodes: tuple[Node, ...] = ()
    interrelationships: tuple[Interrelationship, ...] = ()
    resources: tuple[Resource, ...] = ()
    commitments: tuple[Commitment, ...] = ()
    schedules: tuple[ScheduleSpec, ...] = ()
    criteria: tuple[EvaluationCriteria, ...] = ()
    attributes: tuple[Attributes, ...] = ()

    def model_copy(
        self, *, update: Mapping[str, object] | None = None, deep: bool = False
    ) -> Structure:
        """A copy with ``update`` applied; its index is rebuilt, not shared."""
        copy = super().model_copy(update=update, deep=deep)
        _drop_cached(copy, ("index",))
        return copy

    @cached_property
    def index(self) -> StructureIndex:
        """Lookup tables derived from the structure, built once per instance."""
        return StructureIndex(self)

    def node(self, label: str) -> Task | Method:
        """The node called ``label``; raises ``KeyError`` if there is none."""
        return self.index.nodes[label]

    def method(self, label: str) -> Method:
        """The method called ``label``; raises ``KeyError`` if there is none."""
        return self.index.methods[label]


@final
class StructureIndex:
    """Derived, read-only lookups of a :class:`Structure`.

    Attributes:
        nodes: label -> node.
        methods: label -> method.
        parents: label -> labels of the tasks that list it in ``subtasks``.
        resources: label -> resource.
        into: label -> interrelationships whose target is that label, file order.
        out_of: label -> interrelationships whose source is that label, file order.
        groups: labels of the task groups, file order.
        has_limits: whether any interrelationship is a ``limits``.
    """

    __slots__ = (
        "nodes",
        "methods",
        "parents",
        "resources",
        "into",
        "out_of",
        "groups",
        "has_limits",
        "_timing",
        "_graph_problem",
    )

    def __init__(self, structure: Structure) -> None:
        self.nodes: Mapping[str, Task | Method] = {n.label: n for n in structure.nodes}
        self.methods: Mapping[str, Method] = {
            n.label: n for n in structure.nodes if isinstance(n, Method)
        }
        parents: dict[str, list[str]] = {}
        for node in structure.nodes:
            if isinstance(node, Task):
                for child in node.subtasks:
                    parents.setdefault(child, []).append(node.label)
        self.parents: Mapping[str, tuple[str, ...]] = {k: tuple(v) for k, v in parents.items()}
        self.resources: Mapping[str, Resource] = {r.label: r for r in structure.resources}
        into: dict[str, list[Interrelationship]] = {}
        out_of: dict[str, list[Interrelationship]] = {}
        for nle in structure.interrelationships:
            into.setdefault(nle.target, []).append(nle)
            out_of.setdefault(nle.source, []).append(nle)
        self.into: Mapping[str, tuple[Interrelationship, ...]] = {
            k: tuple(v) for k, v in into.items()
        }
        self.out_of: Mapping[str, tuple[Interrelationship, ...]] = {
            k: tuple(v) for k, v in out_of.items()
        }
        self.groups: tuple[str, ...] = tuple(
            n.label for n in structure.nodes if isinstance(n, Task) and n.is_group
        )
        self.has_limits = any(n.kind is NleKind.LIMITS for n in structure.interrelationships)
        self._timing: dict[str, tuple[float, float]] = {}
        self._graph_problem: str | None | bool = False  # False: not checked yet

    def graph_problem(self) -> str | None:
        """Why the structure cannot be evaluated (unknown child, cycle, dangling NLE), or ``None``.

        Checked once per structure; :func:`taems.evaluate` refuses such a graph,
        which only a structure built by hand without :func:`taems.validate` can have.
        """
        if self._graph_problem is not False:
            return self._graph_problem if isinstance(self._graph_problem, str) else None
        problem: str | None = None
        state: dict[str, int] = {}  # 1 on the current path, 2 done
        for root in self.nodes:
            if problem is not None or root in state:
                continue
            stack = [(root, iter(self._children(root)))]
            state[root] = 1
            while stack and problem is None:
                label, children = stack[-1]
                child = next(children, None)
                if child is None:
                    state[label] = 2
                    stack.pop()
                elif child not in self.nodes:
                    problem = f"task {label!r} has unknown subtask {child!r}"
                elif state.get(child) == 1:
                    problem = f"cycle in subtasks through {label!r} and {child!r}"
                elif child not in state:
                    state[child] = 1
                    stack.append((child, iter(self._children(child))))
        for nles in self.into.values():
            for nle in nles:
                if problem is not None:
                    break
                if nle.kind is NleKind.LIMITS:
                    known = nle.source in self.resources and nle.target in self.methods
                elif nle.kind in (NleKind.CONSUMES, NleKind.PRODUCES):
                    known = nle.source in self.methods and nle.target in self.resources
                else:
                    known = nle.source in self.nodes and nle.target in self.nodes
                if not known:
                    problem = f"{nle.kind.value} {nle.label!r} names an unknown or wrong spec"
        self._graph_problem = problem
        return problem

    def _children(self, label: str) -> tuple[str, ...]:
        node = self.nodes[label]
        return node.subtasks if isinstance(node, Task) else ()

    def mark_ancestors(self, label: str, marked: set[str]) -> None:
        """Add ``label`` and every ancestor of it to ``marked`` (stopping where already marked).

        The evaluator marks what a run touches, so it computes qualities only there.
        """
        stack = [label]
        while stack:
            current = stack.pop()
            if current in marked:
                continue
            marked.add(current)
            stack.extend(self.parents.get(current, ()))

    def window(self, label: str) -> tuple[float, float]:
        """``(effective earliest start, effective deadline)`` of a node.

        The earliest start is the maximum of the node's and its ancestors'
        ``earliest_start_time`` and ``arrival_time`` (0 when none is given); the
        deadline is the minimum of theirs (infinity when none is given).
        """
        cached = self._timing.get(label)
        if cached is not None:
            return cached
        node = self.nodes[label]
        est = max(node.earliest_start_time or 0.0, node.arrival_time or 0.0)
        deadline = node.deadline if node.deadline is not None else float("inf")
        # Mark before recursing so a (invalid) cycle terminates instead of recursing forever.
        self._timing[label] = (est, deadline)
        for parent in self.parents.get(label, ()):
            parent_est, parent_deadline = self.window(parent)
            est = max(est, parent_est)
            deadline = min(deadline, parent_deadline)
        self._timing[label] = (est, deadline)
        return est, deadline

    def max_quality(self, label: str) -> float:
        """The largest quality the node can reach, by its QAF over the children's maxima."""
        node = self.nodes[label]
        if isinstance(node, Method):
            return max((o.quality.max for o in node.outcomes), default=0.0)
        children = [
            self.max_quality(c) * self.nodes[c].weighting_factor
            for c in node.subtasks
            if c in self.nodes
        ]
        if not children:
            return 0.0
        if node.qaf in (Qaf.Q_SUM, Qaf.Q_SUM_ALL, Qaf.Q_SEQ_SUM):
            return sum(children)
        if node.qaf in (Qaf.Q_MIN, Qaf.Q_SEQ_MIN):
            return min(children)
        return max(children)
