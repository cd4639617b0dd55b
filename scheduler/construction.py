"""Schedule construction: order an alternative's methods and give them times (DTC step 3).

The order is a topological sort of *hard* precedences (an enabler before what it
enables, the children of a ``q_seq_*`` task in listed order) with *soft* ones
added when they do not close a cycle: a facilitating method before the one it
speeds up, a hindered or disabled method before the method that would spoil it,
a producer before a consumer of the same consumable resource when that resource
limits some method. Among the methods that are ready, the earliest effective
deadline goes first, then the earliest EST, then the structure's order (a
deterministic tie-break).

Times come from a pass over the order with each method's expected duration,
changed by the NLEs already active at its start (``TAEMS.md`` section 3) and by
resource limits. A method that would finish after its effective deadline earns
nothing, so it is dropped, and so is anything it was to enable. These times are
the schedule's plan; its quality, cost and duration come from ``taems.evaluate``.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Container, Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import pairwise

from scheduler._view import Effect, EffectView, View
from scheduler.result import Element

__all__ = ["Window", "construct", "order", "place", "precedences"]


@dataclass(frozen=True, slots=True)
class Window:
    """When committed work may happen: start no earlier than ``est``, finish by ``deadline``."""

    est: float = 0.0
    deadline: float = math.inf


def construct(
    view: View,
    methods: Iterable[str],
    *,
    now: float,
    promises: Mapping[str, Window],
    obligations: Mapping[str, Window],
    done: Mapping[str, float],
) -> tuple[Element, ...]:
    """Order and time the local, not yet done ``methods``.

    Args:
        view: The structure.
        methods: The alternative (may include nonlocal and done methods, which
            are not placed but enable others).
        now: Nothing starts before this time.
        promises: Windows other agents committed to for nonlocal methods: a
            method they enable must run inside the window (a joint action).
        obligations: Windows this agent committed to for its own methods.
        done: Methods already executed and their observed quality ratio
            (quality / maximum quality), which drives their NLEs.

    Returns:
        The elements in start order.
    """
    chosen = frozenset(methods)
    todo = [m for m in chosen if view.methods[m].local and m not in done]
    return place(
        view,
        order(view, todo, chosen, obligations),
        now=now,
        chosen=chosen,
        promises=promises,
        obligations=obligations,
        done=done,
    )


def precedences(view: View, todo: Iterable[str]) -> dict[str, set[str]]:
    """The hard precedences among ``todo``: each label -> the labels that must follow it.

    An enabler comes before what it enables (else the target runs unenabled), and
    the children of a ``q_seq_*`` task come in listed order (else the task earns 0,
    ``TAEMS.md`` section 2). Every order the scheduler builds or tries keeps these,
    except where enables form a cycle and no order can.
    """
    members = set(todo)
    after: dict[str, set[str]] = {m: set() for m in members}
    for effect in view.effects:
        if effect.kind is Effect.ENABLES and effect.target in members:
            for source in _scheduled_under(view, effect.source, members):
                if source != effect.target:
                    after[source].add(effect.target)
    for task in view.tasks.values():
        if not task.sequential:
            continue
        groups = [_scheduled_under(view, child, members) for child in task.children]
        groups = [g for g in groups if g]
        for earlier, later in pairwise(groups):
            for before in earlier:
                after[before].update(later)
    return after


def order(
    view: View,
    todo: Sequence[str],
    chosen: frozenset[str],
    obligations: Mapping[str, Window],
) -> list[str]:
    """The heuristic order of ``todo`` (see the module docstring)."""
    members = set(todo)
    successors = precedences(view, todo)
    indegree: dict[str, int] = dict.fromkeys(todo, 0)
    for later in successors.values():
        for label in later:
            indegree[label] += 1

    soft: list[tuple[str, str]] = []
    for effect in view.effects:
        sources = _scheduled_under(view, effect.source, members)
        if effect.kind is Effect.FACILITATES:
            soft.extend((s, effect.target) for s in sources if effect.target in members)
        elif effect.kind in (Effect.HINDERS, Effect.DISABLES):
            soft.extend((effect.target, s) for s in sources if effect.target in members)
        elif effect.kind is Effect.PRODUCES:
            resource = view.resources.get(effect.target)
            limited = any(e.kind is Effect.LIMITS for e in view.out_of.get(effect.target, ()))
            relevant = resource is not None and resource.consumable and limited
            if relevant and effect.source in members:
                for use in view.effects:
                    if use.kind is Effect.CONSUMES and use.target == effect.target:
                        if use.source in members and use.source != effect.source:
                            soft.append((effect.source, use.source))
    for before, after in soft:
        if (
            before != after
            and after not in successors[before]
            and not _reaches(successors, after, before)
        ):
            successors[before].add(after)
            indegree[after] += 1

    def key(label: str) -> tuple[float, float, int]:
        method = view.methods[label]
        deadline = method.deadline
        if label in obligations:
            deadline = min(deadline, obligations[label].deadline)
        return (deadline, method.est, method.order)

    ready = [(key(m), m) for m in todo if indegree[m] == 0]
    heapq.heapify(ready)
    result: list[str] = []
    while ready:
        _, label = heapq.heappop(ready)
        result.append(label)
        for nxt in sorted(successors[label], key=lambda m: view.methods[m].order):
            indegree[nxt] -= 1
            if indegree[nxt] == 0:
                heapq.heappush(ready, (key(nxt), nxt))
    if len(result) < len(todo):  # a cycle of enables: the rest by key, evaluate judges it
        placed = set(result)
        result.extend(sorted((m for m in todo if m not in placed), key=key))
    return result


def place(
    view: View,
    sequence: Sequence[str],
    *,
    now: float,
    chosen: frozenset[str],
    promises: Mapping[str, Window],
    obligations: Mapping[str, Window],
    done: Mapping[str, float],
) -> tuple[Element, ...]:
    """Give each method of ``sequence`` a start and finish, in that order, one at a time.

    Methods run one after another (one agent, one thing at a time), each as early
    as its EST, its enablers and its windows allow.
    """
    levels = {label: r.state for label, r in view.resources.items()}
    ratio: dict[str, float] = dict(done)  # quality ratio of each method with quality
    ready_at: dict[str, float] = dict.fromkeys(done, now)
    dropped: set[str] = set()
    elements: list[Element] = []
    cursor = now
    for label in sequence:
        method = view.methods[label]
        start = max(cursor, now, method.est)
        deadline = method.deadline
        window = obligations.get(label)
        if window is not None:
            start = max(start, window.est)
            deadline = min(deadline, window.deadline)
        blocked = False
        for effect in view.effects_into(label, Effect.ENABLES):
            source = effect.source
            promise = promises.get(source)
            if promise is not None:
                # A joint action runs inside the promised window; failing that, the
                # method waits for the promised result (taems.evaluate's two cases).
                start = max(start, promise.est)
                length = _duration(view, label, start, ready_at, ratio, levels)
                if start + length > promise.deadline:
                    start = max(start, promise.deadline)
                continue
            times = _source_ready(view, source, chosen, ready_at, dropped)
            if times is None:
                continue  # not in the plan: the method runs unenabled (evaluate says 0)
            if math.isinf(times):
                blocked = True
                break
            start = max(start, times + effect.delay)
        if blocked:
            dropped.add(label)
            continue
        duration = _duration(view, label, start, ready_at, ratio, levels)
        finish = start + duration
        if finish > deadline:
            dropped.add(label)
            continue
        _use_resources(view, label, duration, levels)
        elements.append(Element(label, start, finish))
        ratio[label] = method.quality / method.max_quality if method.max_quality > 0 else 0.0
        ready_at[label] = finish
        cursor = finish
    return tuple(elements)


def _scheduled_under(view: View, label: str, members: Container[str]) -> list[str]:
    """The members that are ``label`` or lie under task ``label``, in structure order."""
    if label in view.methods:
        return [label] if label in members else []
    task = view.tasks.get(label)
    if task is None:
        return []
    found: list[str] = []
    for child in task.children:
        found.extend(_scheduled_under(view, child, members))
    return found


def _reaches(successors: Mapping[str, set[str]], start: str, goal: str) -> bool:
    stack, seen = [start], {start}
    while stack:
        node = stack.pop()
        if node == goal:
            return True
        for nxt in successors[node]:
            if nxt not in seen:
                seen.add(nxt)
                stack.append(nxt)
    return False


def _source_ready(
    view: View,
    source: str,
    chosen: frozenset[str],
    ready_at: Mapping[str, float],
    dropped: set[str],
) -> float | None:
    """When an enabler has quality: ``None`` if not planned, ``inf`` if planned but lost."""
    planned = _scheduled_under(view, source, chosen)
    if not planned:
        return None
    finished = [ready_at[m] for m in planned if m in ready_at]
    if not finished:
        return math.inf if all(m in dropped for m in planned) else None
    return max(finished)


def _duration(
    view: View,
    label: str,
    start: float,
    ready_at: Mapping[str, float],
    ratio: Mapping[str, float],
    levels: Mapping[str, float],
) -> float:
    method = view.methods[label]
    duration = method.duration
    for effect in view.into.get(label, ()):
        if effect.kind in (Effect.FACILITATES, Effect.HINDERS):
            r = _active_ratio(view, effect, start, ready_at, ratio)
            if effect.kind is Effect.FACILITATES:
                duration *= max(0.0, 1.0 - effect.duration_power * r)
            else:
                duration *= 1.0 + effect.duration_power * r
        elif effect.kind is Effect.LIMITS and _limited(view, effect.source, label, levels):
            duration *= 1.0 + effect.duration_power
    return duration


def _active_ratio(
    view: View,
    effect: EffectView,
    start: float,
    ready_at: Mapping[str, float],
    ratio: Mapping[str, float],
) -> float:
    sources = _scheduled_under(view, effect.source, ready_at)
    active = [m for m in sources if ready_at[m] + effect.delay <= start]
    if not active:
        return 0.0
    return max(ratio.get(m, 0.0) for m in active)


def _limited(view: View, resource_label: str, label: str, levels: Mapping[str, float]) -> bool:
    resource = view.resources.get(resource_label)
    if resource is None:
        return False
    level = levels[resource_label]
    if resource.out_of_bounds(level):
        return True
    method = view.methods[label]
    change = 0.0
    for effect in view.out_of.get(label, ()):
        if effect.target != resource_label:
            continue
        amount = effect.amount * (method.duration if effect.per_time_unit else 1.0)
        if effect.kind is Effect.CONSUMES:
            change -= amount
        elif effect.kind is Effect.PRODUCES:
            change += amount
    return resource.out_of_bounds(level + change)


def _use_resources(view: View, label: str, duration: float, levels: dict[str, float]) -> None:
    """Apply a consumable resource's change; a non-consumable one is restored at the end."""
    for effect in view.out_of.get(label, ()):
        resource = view.resources.get(effect.target)
        if resource is None or not resource.consumable:
            continue
        amount = effect.amount * (duration if effect.per_time_unit else 1.0)
        if effect.kind is Effect.CONSUMES:
            levels[effect.target] -= amount
        elif effect.kind is Effect.PRODUCES:
            levels[effect.target] += amount
