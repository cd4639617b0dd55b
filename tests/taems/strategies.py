"""Hypothesis strategies for distributions and whole (valid) task structures."""

from __future__ import annotations

from hypothesis import strategies as st

import taems

D = taems.Distribution

_values = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
_weights = st.integers(min_value=1, max_value=20)
_labels = st.from_regex(r"[A-Za-z][A-Za-z0-9_\- ();]{0,8}", fullmatch=True)


@st.composite
def distributions(
    draw: st.DrawFn, *, nonnegative: bool = False, size: int = 6
) -> taems.Distribution:
    """A distribution with up to ``size`` points and exact-ish weights."""
    values = draw(
        st.lists(
            st.floats(min_value=0.0, max_value=1e3) if nonnegative else _values,
            min_size=1,
            max_size=size,
            unique=True,
        )
    )
    weights = draw(st.lists(_weights, min_size=len(values), max_size=len(values)))
    total = sum(weights)
    return taems.Distribution((v, w / total) for v, w in zip(values, weights, strict=True))


@st.composite
def structures(draw: st.DrawFn) -> taems.Structure:
    """A valid structure: a tree of tasks over methods, NLEs between methods, resources."""
    names = draw(st.lists(_labels, min_size=3, max_size=12, unique=True))
    agents = draw(st.lists(_labels, min_size=1, max_size=3, unique=True))
    split = draw(st.integers(min_value=1, max_value=max(1, len(names) // 3)))
    task_names, method_names = names[:split], names[split:]
    nodes: list[taems.Task | taems.Method] = []
    # Each task takes children among the later tasks and the methods: a DAG, so no cycles.
    for i, name in enumerate(task_names):
        pool = task_names[i + 1 :] + method_names
        children = draw(st.lists(st.sampled_from(pool), min_size=1, max_size=4, unique=True))
        nodes.append(
            taems.Task(
                label=name,
                agent=draw(st.sampled_from(agents)),
                is_group=i == 0,
                subtasks=tuple(children),
                qaf=draw(st.sampled_from(list(taems.Qaf))),
                deadline=draw(st.none() | st.floats(min_value=0, max_value=100)),
                earliest_start_time=draw(st.none() | st.floats(min_value=0, max_value=100)),
                is_nonlocal=draw(st.booleans()),
            )
        )
    for name in method_names:
        count = draw(st.integers(min_value=1, max_value=3))
        weights = draw(st.lists(_weights, min_size=count, max_size=count))
        outcomes = tuple(
            taems.Outcome(
                label=f"o{k}",
                density=w / sum(weights),
                quality=draw(distributions(nonnegative=True, size=3)),
                duration=draw(distributions(nonnegative=True, size=3)),
                cost=draw(distributions(nonnegative=True, size=3)),
            )
            for k, w in enumerate(weights)
        )
        nodes.append(
            taems.Method(
                label=name,
                agent=draw(st.sampled_from(agents)),
                outcomes=outcomes,
                weighting_factor=draw(st.sampled_from([1.0, 0.5, 2.0])),
                arrival_time=draw(st.none() | st.floats(min_value=0, max_value=10)),
            )
        )
    nles = []
    kinds = [
        taems.NleKind.ENABLES,
        taems.NleKind.DISABLES,
        taems.NleKind.FACILITATES,
        taems.NleKind.HINDERS,
    ]
    for k in range(draw(st.integers(min_value=0, max_value=3))):
        kind = draw(st.sampled_from(kinds))
        powered = kind in (taems.NleKind.FACILITATES, taems.NleKind.HINDERS)
        nles.append(
            taems.Interrelationship(
                kind=kind,
                label=f"nle{k}",
                source=draw(st.sampled_from(names)),
                target=draw(st.sampled_from(method_names)),
                delay=draw(distributions(nonnegative=True, size=2)),
                quality_power=draw(distributions(nonnegative=True, size=2)) if powered else None,
            )
        )
    resources = [
        taems.Resource(label="R", consumable=draw(st.booleans()), state=draw(st.floats(0, 50)))
    ]
    nles.append(
        taems.Interrelationship(
            kind=taems.NleKind.CONSUMES,
            label="use",
            source=method_names[0],
            target="R",
            amount=draw(distributions(nonnegative=True, size=2)),
            model=draw(st.sampled_from(list(taems.ResourceModel))),
        )
    )
    nles.append(
        taems.Interrelationship(
            kind=taems.NleKind.LIMITS,
            label="limit",
            source="R",
            target=draw(st.sampled_from(method_names)),
            quality_power=D.point(0.5),
            duration_power=D.point(1.0),
        )
    )
    return taems.Structure(
        agents=tuple(taems.Agent(label=a) for a in agents),
        nodes=tuple(nodes),
        interrelationships=tuple(nles),
        resources=tuple(resources),
        commitments=(taems.Commitment(label="c", task=task_names[0], deadline=5.0),),
        schedules=(
            taems.ScheduleSpec(
                label="s", elements=(taems.ScheduleElement(method=method_names[0], start=0.0),)
            ),
        ),
        attributes=(taems.Attributes(label=method_names[0], values=(("note", "a b"),)),),
    )
