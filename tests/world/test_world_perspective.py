"""The perspective layer: exactly what is in range, for all agents at once."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from world import (
    MoveTo,
    Physics,
    Scenario,
    comm_graph,
    decode_percept,
    encode_percept,
    in_comm_range,
    pairs_within,
    pairs_within_naive,
    perceive_all,
)

# Millimetre resolution: squared distances of ordinary coordinates never underflow.
millimetres = st.integers(-500_000, 500_000).map(lambda v: v / 1000)
coords = arrays(np.float64, st.tuples(st.integers(0, 60), st.just(2)), elements=millimetres)


@settings(max_examples=60, deadline=None)
@given(points=coords, data=st.data())
def test_grid_matches_all_pairs(points: np.ndarray, data: st.DataObject) -> None:
    radii = data.draw(
        arrays(
            np.float64, (len(points),), elements=st.integers(0, 200_000).map(lambda v: v / 1000)
        ),
        label="radii",
    )
    grid = pairs_within(points, radii, points, skip_self=True)
    naive = pairs_within_naive(points, radii, points, skip_self=True)
    assert grid.as_set() == naive.as_set()
    assert len(grid.q) == len(naive.q)
    assert np.all(np.diff(grid.q) >= 0)


@settings(max_examples=40, deadline=None)
@given(centres=coords, points=coords, radius=st.floats(0.5, 300))
def test_grid_matches_all_pairs_between_sets(
    centres: np.ndarray, points: np.ndarray, radius: float
) -> None:
    radii = np.full(len(centres), radius)
    grid = pairs_within(centres, radii, points, skip_self=False)
    naive = pairs_within_naive(centres, radii, points, skip_self=False)
    assert grid.as_set() == naive.as_set()


def test_radius_is_inclusive_and_self_is_skipped() -> None:
    points = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 4.1]])
    pairs = pairs_within(points, np.array([5.0, 0.0, 0.0]), points, skip_self=True)
    assert pairs.as_set() == {(0, 1)}


def test_percept_has_exactly_the_objects_in_range_and_follows_motion(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    physics.submit("recAgent", MoveTo((60.0, 200.0)))
    seen_over_time: list[bool] = []
    for _ in range(700):
        physics.step()
        snap = physics.snapshot()
        perception = perceive_all(snap)
        for row, name in enumerate(snap.agents):
            percept = perception.percept(row)
            me = snap.positions[row]
            radius = two_agents.agent(name).sensor_radius
            expected_objects = {
                obj
                for obj, pos in zip(snap.objects, snap.object_positions, strict=True)
                if np.hypot(*(pos - me)) <= radius
            }
            expected_agents = {
                other
                for j, other in enumerate(snap.agents)
                if j != row and np.hypot(*(snap.positions[j] - me)) <= radius
            }
            assert {o.name for o in percept.objects} == expected_objects
            assert {a.name for a in percept.agents} == expected_agents
            assert percept.position == (float(me[0]), float(me[1]))
        rec = perception.percept(snap.index("recAgent"))
        seen_over_time.append(any(o.name == "destination" for o in rec.objects))
    # The marker comes into range as recAgent approaches it and leaves as it passes.
    first = seen_over_time.index(True)
    last = len(seen_over_time) - 1 - seen_over_time[::-1].index(True)
    assert 0 < first < last < len(seen_over_time) - 1
    assert all(seen_over_time[first : last + 1])


def test_percept_round_trips_the_wire(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    physics.step()
    percept = perceive_all(physics.snapshot()).percept(0, events=("sensor_begin destination",))
    assert decode_percept(encode_percept(percept)) == percept


def test_comm_graph_and_single_check_agree(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    physics.submit("commAgent", MoveTo((500.0, 200.0)))
    reachable: list[bool] = []
    for _ in range(600):
        physics.step()
        snap = physics.snapshot()
        graph = comm_graph(snap)
        both = graph.reaches("commAgent", "recAgent")
        assert both == in_comm_range(snap, "commAgent", "recAgent")
        assert graph.neighbours("commAgent") == (("recAgent",) if both else ())
        reachable.append(both)
    # 680 m apart at the start with a 300 m radio; within range once commAgent is closer.
    assert reachable[0] is False and reachable[-1] is True
