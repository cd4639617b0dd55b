"""The textual TTAEMS format: :func:`parse`, :func:`loads`, :func:`load` and :func:`dumps`.

The grammar is ``../shared/TAEMS.md`` section 5, the format of the UMass TAEMS
library: keywords are case-insensitive, ``;`` comments run to the end of the line,
fields come in any order (except in ``spec_evaluation_criteria``) and each at most
once. Unknown specs and fields are errors that name the file, line, column, spec
and what was expected; nothing is silently dropped.

Where the published grammar is silent, agentrt reads **[agentrt]**:

* ``spec_schedule``: ``(label S) (agent A) (schedule_elements (M (start_time 0)) ...)``.
* ``spec_evaluation_criteria``: ``(label C) (agent A) (quality_weight w)
  (cost_weight w) (duration_weight w)``, in that order, any of them omitted.
* ``spec_consumes``/``spec_produces``: the amount is ``(amount DIST)`` (also
  accepted as ``(consumes DIST)``/``(produces DIST)``), ``(model per_time_unit)``
  (``per_time_click`` is accepted as its old name) or ``duration_independent``.
* ``spec_attributes``: ``(label X)`` then any ``(name value)`` fields.
* ``weighting_factor N`` on tasks and methods; ``arrival_time`` on methods too.
* Defaults for omitted fields: ``qaf`` is ``q_sum``, an outcome's ``density`` is 1
  and a missing quality/duration/cost distribution is 0 with certainty; a missing
  density sum or outcome is then reported by validation, not guessed.

:func:`dumps` writes a canonical form (lower-case keywords, fixed field order,
defaults omitted) so that ``loads(dumps(s)) == s`` for every structure.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import NoReturn, TypeVar, final

from taems._exceptions import DistributionError, Location, ParseError, StructureError
from taems.distribution import Distribution
from taems.io._sexpr import (
    Node,
    Text,
    flat_field,
    is_quoted,
    offset_of,
    read_fast,
    read_located,
)
from taems.model import (
    Agent,
    Attributes,
    Commitment,
    CommitmentType,
    EvaluationCriteria,
    Interrelationship,
    Method,
    NleKind,
    Outcome,
    Qaf,
    Resource,
    ResourceModel,
    ScheduleElement,
    ScheduleSpec,
    Structure,
    Task,
)
from taems.validation import validate

E = TypeVar("E", bound=Enum)

__all__ = ["Parsed", "SourceMap", "dumps", "load", "loads", "parse"]


@final
class SourceMap:
    """Where each spec and field of a parsed structure was written.

    Positions are only worked out when first asked for (by re-reading the text
    with the located reader), so parsing a valid file pays nothing for them.
    """

    __slots__ = ("_text", "_specs", "_fields")

    def __init__(self, text: Text | None = None) -> None:
        self._text = text
        self._specs: dict[str, list[int]] | None = None
        self._fields: dict[tuple[str, str], list[int]] = {}

    def add(self, label: str, offset: int, fields: dict[str, int]) -> None:
        """Record a spec; specs sharing a label are kept in file order."""
        if self._specs is None:
            self._specs = {}
        self._specs.setdefault(label, []).append(offset)
        for name, at in fields.items():
            self._fields.setdefault((label, name), []).append(at)

    def locate(
        self, label: str, field_name: str | None = None, *, occurrence: int = 0
    ) -> Location | None:
        """Where the field (else the spec) of the ``occurrence``-th spec ``label`` is.

        ``None`` when the structure was not read from text or nothing matches.
        """
        if self._text is None:
            return None
        if self._specs is None:
            self._specs = {}
            builder = _Builder(self)
            for spec in read_located(self._text):
                builder.spec(spec)
        if field_name is not None:
            fields = self._fields.get((label, field_name), [])
            if occurrence < len(fields):
                return self._text.locate(fields[occurrence])
        specs = self._specs.get(label, [])
        if occurrence < len(specs):
            return self._text.locate(specs[occurrence])
        return None


@final
@dataclass(frozen=True)
class Parsed:
    """A structure and where its parts were written (for error messages)."""

    structure: Structure
    source: SourceMap


def load(path: str | Path) -> Structure:
    """Read and validate the TTAEMS file at ``path``.

    Raises:
        OSError: the file cannot be read.
        ParseError: the text is malformed.
        StructureError: the structure is inconsistent (every problem, with lines).
    """
    path = Path(path)
    return loads(path.read_text(encoding="utf-8"), file=str(path))


def loads(text: str, *, file: str = "<string>") -> Structure:
    """Parse and validate TTAEMS ``text``; ``file`` names it in error messages.

    Raises:
        ParseError: the text is malformed.
        StructureError: the structure is inconsistent.
    """
    parsed = parse(text, file=file)
    issues = validate(parsed.structure, parsed.source)
    if issues:
        raise StructureError(issues)
    return parsed.structure


def parse(text: str, *, file: str = "<string>") -> Parsed:
    """Parse TTAEMS ``text`` without checking references between specs.

    Raises:
        ParseError: the text is malformed (file, line, column, spec, expected).
    """
    source = Text(text, file)
    tree = read_fast(text)
    if tree is not None:
        fast = _Builder(SourceMap(source), record=False)
        try:
            for spec in tree:
                fast.spec(spec)
            return Parsed(fast.structure(), fast.source)
        except _Problem:
            pass  # read it again, with positions, to say where
    located = _Builder(SourceMap(source))
    try:
        for spec in read_located(source):
            located.spec(spec)
    except _Problem as problem:
        raise ParseError(
            source.locate(problem.offset), problem.spec, problem.expected, problem.found
        ) from None
    return Parsed(located.structure(), located.source)


class _Problem(Exception):
    """A parse error at an offset; :func:`parse` turns it into a :class:`ParseError`."""

    def __init__(self, offset: int, spec: str, expected: str, found: str) -> None:
        super().__init__(expected)
        self.offset = offset
        self.spec = spec
        self.expected = expected
        self.found = found


# -- reading -----------------------------------------------------------------------------


class _Fields:
    """The fields of one spec, by lower-cased name, each read at most once."""

    def __init__(
        self,
        spec: str,
        items: Iterable[Node],
        allowed: _Allowed,
        cache: dict[tuple[Node, ...], Distribution],
    ) -> None:
        self.spec = spec
        self.cache = cache
        self.allowed = allowed
        values: dict[str, list[Node]] = {}
        self.values = values
        names = allowed.names
        for item in items:
            flat = flat_field(item)
            if flat:
                item = flat  # the fast tree: a field of atoms only, kept as one string
            if type(item) is list and item and type(item[0]) is str:
                name = item[0].lower()  # the fast tree: plain lists and strings
            else:
                if not isinstance(item, list) or not item:
                    raise _Problem(_where(item), spec, "a field '(name value ...)'", _show(item))
                head = item[0]
                if not isinstance(head, str) or is_quoted(head):
                    raise _Problem(_where(head), spec, "a field name", _show(head))
                name = head.lower()
            if name not in names or name in values:
                self._reject(item, name)
            values[name] = item

    def _reject(self, item: list[Node], name: str) -> NoReturn:
        head = item[0]
        if name in self.values:
            raise _Problem(
                offset_of(head), self.spec, f"{name} at most once", f"a second ({name} ...)"
            )
        raise _Problem(
            offset_of(head),
            self.spec,
            "one of the fields " + ", ".join(self.allowed.order),
            repr(name),
        )

    @property
    def order(self) -> list[str]:
        """Field names in the order written."""
        return list(self.values)

    def args(self, name: str) -> list[Node]:
        return self.values[name][1:]

    def has(self, name: str) -> bool:
        return name in self.values

    def field_offset(self, name: str) -> int:
        return offset_of(self.values[name])

    def atom(self, name: str) -> str:
        args = self.args(name)
        if len(args) != 1 or not isinstance(args[0], str):
            raise _Problem(self.field_offset(name), self.spec, f"({name} ID)", _count(args))
        return args[0]

    def choice(self, name: str, kind: type[E], default: E, what: str) -> E:
        """The enum member that field ``name`` spells (any case), or ``default`` if absent."""
        if not self.has(name):
            return default
        text = self.atom(name).lower()
        try:
            return kind(text)
        except ValueError:
            choices = ", ".join(str(member.value) for member in kind)
            raise _Problem(
                self.field_offset(name), self.spec, f"{what}: {choices}", repr(text)
            ) from None

    def atoms(self, name: str) -> tuple[str, ...]:
        out = []
        for arg in self.args(name):
            if not isinstance(arg, str):
                raise _Problem(offset_of(arg), self.spec, f"labels in ({name} ...)", "a list")
            out.append(arg)
        return tuple(out)

    def number(self, name: str) -> float:
        args = self.args(name)
        if len(args) != 1 or not isinstance(args[0], str):
            raise _Problem(self.field_offset(name), self.spec, f"({name} NUMBER)", _count(args))
        return _number(args[0], self.spec, name)

    def flag(self, name: str) -> bool:
        if not self.has(name):
            return False
        if self.args(name):
            raise _Problem(self.field_offset(name), self.spec, f"({name}) with no value", "values")
        return True

    def distribution(self, name: str) -> Distribution:
        field = self.values[name]
        key: tuple[Node, ...] | None = tuple(field)
        try:
            cached = self.cache.get(key) if key is not None else None
        except TypeError:  # a nested list: unhashable, and reported by _distribution
            key, cached = None, None
        if cached is None:
            cached = _distribution(field[1:], field, self.spec, name)
            if key is not None:
                self.cache[key] = cached
        return cached

    def optional(self, name: str, read: Callable[[str], float]) -> float | None:
        return read(name) if self.has(name) else None


def _where(item: Node) -> int:
    return offset_of(item)


def _show(item: Node) -> str:
    return repr(item) if isinstance(item, str) else "a list"


def _count(args: list[Node]) -> str:
    if not args:
        return "no value"
    if len(args) == 1:
        return _show(args[0])
    return f"{len(args)} values"


def _number(atom: Node, spec: str, name: str) -> float:
    if not isinstance(atom, str):
        raise _Problem(offset_of(atom), spec, f"a number in ({name} ...)", "a list")
    try:
        value = float(atom)
    except ValueError:
        expected = f"a number in ({name} ...)"
        raise _Problem(offset_of(atom), spec, expected, repr(atom)) from None
    if not math.isfinite(value) or is_quoted(atom):
        raise _Problem(offset_of(atom), spec, f"a finite number in ({name} ...)", repr(atom))
    return value


def _distribution(args: list[Node], where: Node, spec: str, name: str) -> Distribution:
    numbers: list[float] | None = None
    if args and all(type(a) is str for a in args):  # the fast tree: plain strings
        try:
            numbers = [float(a) for a in args if isinstance(a, str)]
        except ValueError:
            numbers = None
        if numbers is not None and not math.isfinite(math.fsum(numbers)):
            numbers = None
    if numbers is None:
        numbers = [_number(a, spec, name) for a in args]
    if not numbers:
        raise _Problem(
            offset_of(where), spec, f"value/probability pairs in ({name} ...)", "no value"
        )
    try:
        return Distribution.from_flat(numbers)
    except DistributionError as error:
        expected = f"a distribution in ({name} ...)"
        raise _Problem(offset_of(where), spec, expected, str(error)) from None


@final
class _Allowed:
    """The fields a spec accepts: in order (for messages) and as a set (for lookup)."""

    __slots__ = ("order", "names")

    def __init__(self, *names: str) -> None:
        self.order = names
        self.names = frozenset(names)


_NODE_COMMON = (
    "label",
    "agent",
    "supertasks",
    "arrival_time",
    "earliest_start_time",
    "deadline",
    "nonlocal",
    "weighting_factor",
)
_TASK_FIELDS = _Allowed(*_NODE_COMMON, "subtasks", "qaf")
_METHOD_FIELDS = _Allowed(*_NODE_COMMON, "outcomes")
_NLE_FIELDS = ("label", "agent", "from", "from_outcome", "to", "delay")
_POWERS = ("quality_power", "duration_power", "cost_power")
_RESOURCE_FIELDS = _Allowed("label", "agent", "state", "depleted_at", "overloaded_at")
_COMMITMENT_FIELDS = _Allowed(
    "label",
    "type",
    "from_agent",
    "to_agent",
    "task",
    "importance",
    "minimum_quality",
    "earliest_start_time",
    "deadline",
)
_CRITERIA_FIELDS = _Allowed("label", "agent", "quality_weight", "cost_weight", "duration_weight")
_OUTCOME_FIELDS = _Allowed(
    "density", "quality_distribution", "duration_distribution", "cost_distribution"
)
_RESOURCE_MODELS = {
    "per_time_unit": ResourceModel.PER_TIME_UNIT,
    "per_time_click": ResourceModel.PER_TIME_UNIT,
    "duration_independent": ResourceModel.DURATION_INDEPENDENT,
}

_NLE_NAMES = frozenset(k.value for k in NleKind)
_SPECS = (
    "spec_agent",
    "spec_task_group",
    "spec_task",
    "spec_method",
    "spec_enables",
    "spec_disables",
    "spec_facilitates",
    "spec_hinders",
    "spec_limits",
    "spec_consumes",
    "spec_produces",
    "spec_consumable_resource",
    "spec_non_consumable_resource",
    "spec_commitment",
    "spec_nonlocal_commitment",
    "spec_schedule",
    "spec_evaluation_criteria",
    "spec_attributes",
)


class _Builder:
    """Collects specs in file order, by kind."""

    def __init__(self, source: SourceMap, *, record: bool = True) -> None:
        self.source = source
        self.record = record
        # Equal distribution texts share one (immutable) Distribution.
        self.cache: dict[tuple[Node, ...], Distribution] = {}
        self.agents: list[Agent] = []
        self.nodes: list[Task | Method] = []
        self.nles: list[Interrelationship] = []
        self.resources: list[Resource] = []
        self.commitments: list[Commitment] = []
        self.schedules: list[ScheduleSpec] = []
        self.criteria: list[EvaluationCriteria] = []
        self.attributes: list[Attributes] = []

    def structure(self) -> Structure:
        return Structure(
            agents=tuple(self.agents),
            nodes=tuple(self.nodes),
            interrelationships=tuple(self.nles),
            resources=tuple(self.resources),
            commitments=tuple(self.commitments),
            schedules=tuple(self.schedules),
            criteria=tuple(self.criteria),
            attributes=tuple(self.attributes),
        )

    def spec(self, spec: list[Node]) -> None:
        if not spec or not isinstance(spec[0], str):
            found = "()" if not spec else "a list"
            raise _Problem(offset_of(spec), "", "a spec name such as spec_task", found)
        head = spec[0]
        name = head.lower()
        if name not in _SPECS:
            raise _Problem(offset_of(head), "", "one of " + ", ".join(_SPECS), repr(head))
        body = spec[1:]
        if name == "spec_agent":
            f = self._fields(name, body, _Allowed("label"), spec)
            self.agents.append(Agent(label=f.atom("label")))
        elif name in ("spec_task_group", "spec_task"):
            self.nodes.append(self._task(name, body, spec))
        elif name == "spec_method":
            self.nodes.append(self._method(name, body, spec))
        elif name in ("spec_consumes", "spec_produces"):
            self.nles.append(self._resource_effect(name, body, spec))
        elif name[5:] in _NLE_NAMES:
            self.nles.append(self._nle(name, body, spec))
        elif name.endswith("consumable_resource"):
            f = self._fields(name, body, _RESOURCE_FIELDS, spec)
            self.resources.append(
                Resource(
                    label=f.atom("label"),
                    agent=f.atom("agent") if f.has("agent") else "",
                    consumable=name == "spec_consumable_resource",
                    state=f.number("state") if f.has("state") else 0.0,
                    depleted_at=f.number("depleted_at") if f.has("depleted_at") else 0.0,
                    overloaded_at=(
                        f.number("overloaded_at") if f.has("overloaded_at") else float("inf")
                    ),
                )
            )
        elif name in ("spec_commitment", "spec_nonlocal_commitment"):
            self.commitments.append(self._commitment(name, body, spec))
        elif name == "spec_schedule":
            self.schedules.append(self._schedule(name, body, spec))
        elif name == "spec_evaluation_criteria":
            self.criteria.append(self._criteria(name, body, spec))
        else:
            self.attributes.append(self._attributes(name, body, spec))

    def _fields(self, name: str, body: list[Node], allowed: _Allowed, spec: list[Node]) -> _Fields:
        f = _Fields(name, body, allowed, self.cache)
        if not f.has("label"):
            raise _Problem(offset_of(spec), name, "a (label ID) field", "none")
        label = f.atom("label")
        if self.record:
            self.source.add(label, offset_of(spec), {n: offset_of(v) for n, v in f.values.items()})
        return f

    def _node_common(self, f: _Fields) -> dict[str, object]:
        return {
            "label": f.atom("label"),
            "agent": f.atom("agent") if f.has("agent") else "",
            "supertasks": f.atoms("supertasks") if f.has("supertasks") else (),
            "arrival_time": f.optional("arrival_time", f.number),
            "earliest_start_time": f.optional("earliest_start_time", f.number),
            "deadline": f.optional("deadline", f.number),
            "weighting_factor": f.number("weighting_factor") if f.has("weighting_factor") else 1.0,
            "is_nonlocal": f.flag("nonlocal"),
        }

    def _task(self, name: str, body: list[Node], spec: list[Node]) -> Task:
        f = self._fields(name, body, _TASK_FIELDS, spec)
        qaf = f.choice("qaf", Qaf, Qaf.Q_SUM, "a QAF")
        return Task.model_validate(
            {
                **self._node_common(f),
                "is_group": name == "spec_task_group",
                "subtasks": f.atoms("subtasks") if f.has("subtasks") else (),
                "qaf": qaf,
            }
        )

    def _method(self, name: str, body: list[Node], spec: list[Node]) -> Method:
        f = self._fields(name, body, _METHOD_FIELDS, spec)
        outcomes = []
        if f.has("outcomes"):
            for item in f.args("outcomes"):
                outcomes.append(self._outcome(name, item))
        return Method.model_validate({**self._node_common(f), "outcomes": tuple(outcomes)})

    def _outcome(self, spec: str, item: Node) -> Outcome:
        if not isinstance(item, list) or not item or not isinstance(item[0], str):
            raise _Problem(offset_of(item), spec, "an outcome '(ID (density N) ...)'", _show(item))
        label = item[0]
        f = _Fields(spec, item[1:], _OUTCOME_FIELDS, self.cache)
        density = f.number("density") if f.has("density") else 1.0
        if not 0.0 <= density <= 1.0:
            raise _Problem(f.field_offset("density"), spec, "a density in [0, 1]", repr(density))
        zero = Distribution.point(0.0)
        return Outcome(
            label=label,
            density=density,
            quality=f.distribution("quality_distribution")
            if f.has("quality_distribution")
            else zero,
            duration=f.distribution("duration_distribution")
            if f.has("duration_distribution")
            else zero,
            cost=f.distribution("cost_distribution") if f.has("cost_distribution") else zero,
        )

    def _ends(self, f: _Fields, name: str, spec: list[Node]) -> tuple[str, str]:
        for end in ("from", "to"):
            if not f.has(end):
                raise _Problem(offset_of(spec), name, f"a ({end} ID) field", "none")
        return f.atom("from"), f.atom("to")

    def _nle(self, name: str, body: list[Node], spec: list[Node]) -> Interrelationship:
        kind = NleKind(name[5:])
        powered = kind in (NleKind.FACILITATES, NleKind.HINDERS, NleKind.LIMITS)
        f = self._fields(name, body, _Allowed(*_NLE_FIELDS, *(_POWERS if powered else ())), spec)
        source, target = self._ends(f, name, spec)
        return Interrelationship(
            kind=kind,
            label=f.atom("label"),
            agent=f.atom("agent") if f.has("agent") else "",
            source=source,
            target=target,
            source_outcome=f.atom("from_outcome") if f.has("from_outcome") else None,
            delay=f.distribution("delay") if f.has("delay") else Distribution.point(0.0),
            quality_power=f.distribution("quality_power") if f.has("quality_power") else None,
            duration_power=f.distribution("duration_power") if f.has("duration_power") else None,
            cost_power=f.distribution("cost_power") if f.has("cost_power") else None,
        )

    def _resource_effect(self, name: str, body: list[Node], spec: list[Node]) -> Interrelationship:
        kind = NleKind(name[5:])
        synonym = kind.value
        f = self._fields(name, body, _Allowed(*_NLE_FIELDS, "amount", synonym, "model"), spec)
        source, target = self._ends(f, name, spec)
        if f.has("amount") and f.has(synonym):
            raise _Problem(f.field_offset(synonym), name, f"amount or {synonym}, not both", "both")
        amount_field = "amount" if f.has("amount") else synonym
        model = ResourceModel.PER_TIME_UNIT
        if f.has("model"):
            text = f.atom("model").lower()
            if text not in _RESOURCE_MODELS:
                raise _Problem(
                    f.field_offset("model"),
                    name,
                    "per_time_unit or duration_independent",
                    repr(text),
                )
            model = _RESOURCE_MODELS[text]
        return Interrelationship(
            kind=kind,
            label=f.atom("label"),
            agent=f.atom("agent") if f.has("agent") else "",
            source=source,
            target=target,
            source_outcome=f.atom("from_outcome") if f.has("from_outcome") else None,
            delay=f.distribution("delay") if f.has("delay") else Distribution.point(0.0),
            amount=f.distribution(amount_field) if f.has(amount_field) else None,
            model=model,
        )

    def _commitment(self, name: str, body: list[Node], spec: list[Node]) -> Commitment:
        f = self._fields(name, body, _COMMITMENT_FIELDS, spec)
        if not f.has("task"):
            raise _Problem(offset_of(spec), name, "a (task ID) field", "none")
        kind = f.choice("type", CommitmentType, CommitmentType.DEADLINE, "a type")
        return Commitment(
            label=f.atom("label"),
            type=kind,
            from_agent=f.atom("from_agent") if f.has("from_agent") else "",
            to_agent=f.atom("to_agent") if f.has("to_agent") else "",
            task=f.atom("task"),
            importance=f.number("importance") if f.has("importance") else 0.0,
            minimum_quality=f.number("minimum_quality") if f.has("minimum_quality") else 0.0,
            earliest_start_time=f.optional("earliest_start_time", f.number),
            deadline=f.optional("deadline", f.number),
            received=name == "spec_nonlocal_commitment",
        )

    def _schedule(self, name: str, body: list[Node], spec: list[Node]) -> ScheduleSpec:
        f = self._fields(name, body, _Allowed("label", "agent", "schedule_elements"), spec)
        elements = []
        if f.has("schedule_elements"):
            for item in f.args("schedule_elements"):
                if not isinstance(item, list) or not item or not isinstance(item[0], str):
                    raise _Problem(
                        offset_of(item), name, "an element '(METHOD (start_time N))'", _show(item)
                    )
                element = _Fields(name, item[1:], _Allowed("start_time"), self.cache)
                if not element.has("start_time"):
                    raise _Problem(offset_of(item), name, "a (start_time N) field", "none")
                elements.append(ScheduleElement(method=item[0], start=element.number("start_time")))
        return ScheduleSpec(
            label=f.atom("label"),
            agent=f.atom("agent") if f.has("agent") else "",
            elements=tuple(elements),
        )

    def _criteria(self, name: str, body: list[Node], spec: list[Node]) -> EvaluationCriteria:
        f = self._fields(name, body, _CRITERIA_FIELDS, spec)
        positions = [_CRITERIA_FIELDS.order.index(n) for n in f.order]
        for before, after, field_name in zip(positions, positions[1:], f.order[1:], strict=False):
            if after < before:
                raise _Problem(
                    f.field_offset(field_name),
                    name,
                    "fields in the order " + ", ".join(_CRITERIA_FIELDS.order),
                    f"({field_name} ...) after ({_CRITERIA_FIELDS.order[before]} ...)",
                )
        return EvaluationCriteria(
            label=f.atom("label"),
            agent=f.atom("agent") if f.has("agent") else "",
            quality_weight=f.number("quality_weight") if f.has("quality_weight") else 1.0,
            cost_weight=f.number("cost_weight") if f.has("cost_weight") else 0.0,
            duration_weight=f.number("duration_weight") if f.has("duration_weight") else 0.0,
        )

    def _attributes(self, name: str, body: list[Node], spec: list[Node]) -> Attributes:
        names = []
        for item in body:
            item = flat_field(item) or item
            if isinstance(item, list) and item and isinstance(item[0], str):
                names.append(item[0].lower())
        f = self._fields(name, body, _Allowed("label", *dict.fromkeys(names)), spec)
        values: list[tuple[str, str | float]] = []
        for field_name in f.order:
            if field_name == "label":
                continue
            args = f.args(field_name)
            if len(args) != 1 or not isinstance(args[0], str):
                raise _Problem(
                    f.field_offset(field_name), name, f"({field_name} VALUE)", _count(args)
                )
            atom = args[0]
            value: str | float = atom
            if not is_quoted(atom):
                try:
                    value = float(atom)
                except ValueError:
                    value = atom
            values.append((field_name, value))
        return Attributes(label=f.atom("label"), values=tuple(values))


# -- printing ----------------------------------------------------------------------------


def dumps(structure: Structure) -> str:
    """Write ``structure`` as canonical TTAEMS text (``loads(dumps(s)) == s``)."""
    out: list[str] = []
    for agent in structure.agents:
        out.append(f"(spec_agent (label {_label(agent.label)}))")
    for node in structure.nodes:
        out.append(_node(node))
    for nle in structure.interrelationships:
        out.append(_nle_text(nle))
    for resource in structure.resources:
        kind = "consumable" if resource.consumable else "non_consumable"
        fields = [
            f"(label {_label(resource.label)})",
            *_agent(resource.agent),
            f"(state {_num(resource.state)})",
            f"(depleted_at {_num(resource.depleted_at)})",
        ]
        if math.isfinite(resource.overloaded_at):
            fields.append(f"(overloaded_at {_num(resource.overloaded_at)})")
        out.append(_spec(f"spec_{kind}_resource", fields))
    for commitment in structure.commitments:
        out.append(_commitment_text(commitment))
    for schedule in structure.schedules:
        elements = " ".join(
            f"({_label(e.method)} (start_time {_num(e.start)}))" for e in schedule.elements
        )
        out.append(
            _spec(
                "spec_schedule",
                [
                    f"(label {_label(schedule.label)})",
                    *_agent(schedule.agent),
                    f"(schedule_elements {elements})",
                ],
            )
        )
    for criteria in structure.criteria:
        out.append(
            _spec(
                "spec_evaluation_criteria",
                [
                    f"(label {_label(criteria.label)})",
                    *_agent(criteria.agent),
                    f"(quality_weight {_num(criteria.quality_weight)})",
                    f"(cost_weight {_num(criteria.cost_weight)})",
                    f"(duration_weight {_num(criteria.duration_weight)})",
                ],
            )
        )
    for attributes in structure.attributes:
        fields = [f"(label {_label(attributes.label)})"]
        for key, value in attributes.values:
            shown = _num(value) if isinstance(value, float) else _quote(value)
            fields.append(f"({key} {shown})")
        out.append(_spec("spec_attributes", fields))
    return "\n\n".join(out) + "\n"


def _spec(name: str, fields: list[str]) -> str:
    return f"({name}\n" + "\n".join(f"   {f}" for f in fields) + "\n)"


def _num(value: float) -> str:
    return repr(float(value))


def _dist(d: Distribution) -> str:
    return " ".join(f"{_num(v)} {_num(p)}" for v, p in d)


def _label(label: str) -> str:
    if label and not any(c.isspace() or c in _DELIMITER_CHARS for c in label):
        return label
    return _quote(label)


_DELIMITER_CHARS = frozenset('();"')


def _quote(text: str) -> str:
    if '"' in text or "\n" in text:
        raise ValueError(f"{text!r} cannot be written in TTAEMS (a quote or a newline)")
    return f'"{text}"'


def _agent(agent: str) -> list[str]:
    return [f"(agent {_label(agent)})"] if agent else []


def _node(node: Task | Method) -> str:
    fields = [f"(label {_label(node.label)})", *_agent(node.agent)]
    if isinstance(node, Task):
        name = "spec_task_group" if node.is_group else "spec_task"
        fields.append("(subtasks" + "".join(f" {_label(s)}" for s in node.subtasks) + ")")
        fields.append(f"(qaf {node.qaf.value})")
    else:
        name = "spec_method"
    if node.supertasks:
        fields.append("(supertasks" + "".join(f" {_label(s)}" for s in node.supertasks) + ")")
    for key in ("arrival_time", "earliest_start_time", "deadline"):
        value = getattr(node, key)
        if value is not None:
            fields.append(f"({key} {_num(value)})")
    if node.weighting_factor != 1.0:
        fields.append(f"(weighting_factor {_num(node.weighting_factor)})")
    if node.is_nonlocal:
        fields.append("(nonlocal)")
    if isinstance(node, Method):
        outcomes = [
            f"({_label(o.label)} (density {_num(o.density)})"
            f" (quality_distribution {_dist(o.quality)})"
            f" (duration_distribution {_dist(o.duration)})"
            f" (cost_distribution {_dist(o.cost)}))"
            for o in node.outcomes
        ]
        fields.append("(outcomes" + "".join(f"\n      {o}" for o in outcomes) + ")")
    return _spec(name, fields)


def _nle_text(nle: Interrelationship) -> str:
    fields = [
        f"(label {_label(nle.label)})",
        *_agent(nle.agent),
        f"(from {_label(nle.source)})",
        f"(to {_label(nle.target)})",
    ]
    if nle.source_outcome is not None:
        fields.append(f"(from_outcome {_label(nle.source_outcome)})")
    if nle.delay != Distribution.point(0.0):
        fields.append(f"(delay {_dist(nle.delay)})")
    for key in _POWERS:
        power: Distribution | None = getattr(nle, key)
        if power is not None:
            fields.append(f"({key} {_dist(power)})")
    if nle.kind in (NleKind.CONSUMES, NleKind.PRODUCES):
        if nle.amount is not None:
            fields.append(f"(amount {_dist(nle.amount)})")
        fields.append(f"(model {nle.model.value})")
    return _spec(f"spec_{nle.kind.value}", fields)


def _commitment_text(c: Commitment) -> str:
    fields = [f"(label {_label(c.label)})", f"(type {c.type.value})"]
    if c.from_agent:
        fields.append(f"(from_agent {_label(c.from_agent)})")
    if c.to_agent:
        fields.append(f"(to_agent {_label(c.to_agent)})")
    fields.append(f"(task {_label(c.task)})")
    fields.append(f"(importance {_num(c.importance)})")
    fields.append(f"(minimum_quality {_num(c.minimum_quality)})")
    if c.earliest_start_time is not None:
        fields.append(f"(earliest_start_time {_num(c.earliest_start_time)})")
    if c.deadline is not None:
        fields.append(f"(deadline {_num(c.deadline)})")
    name = "spec_nonlocal_commitment" if c.received else "spec_commitment"
    return _spec(name, fields)
