"""A goal can ask for objects to be delivered: put down, not carried, at the goal object."""

from __future__ import annotations

import pytest

from world import Act, MoveTo, Physics, ScenarioError, goal_reached, parse_scenario

SCENARIO = """
[world]
dt = 0.02
[arena]
width = 400
height = 200
[[objects]]
name = "refuge"
position = [50, 100]
radius = 10
[[objects]]
name = "civ"
kind = "civilian"
position = [300, 100]
radius = 5
[[agents]]
name = "amb"
position = [280, 100]
max_speed = 100
max_force = 1000
[[actions]]
name = "pick_up"
kinds = ["civilian"]
effect = "carry"
[[actions]]
name = "drop"
kinds = ["civilian"]
effect = "drop"
[goal]
objects = ["civ"]
at = "refuge"
tolerance = 20
"""


def _steps(physics: Physics, n: int) -> None:
    for _ in range(n):
        physics.step()


def test_goal_needs_the_object_put_down_at_the_refuge() -> None:
    scenario = parse_scenario(SCENARIO)
    physics = Physics(scenario)
    physics.submit("amb", MoveTo((300.0, 100.0)))
    _steps(physics, 100)
    physics.submit("amb", Act("pick_up", "civ"))
    physics.submit("amb", MoveTo((50.0, 100.0)))
    _steps(physics, 400)
    carried = physics.snapshot()
    assert "civ" in carried.carried
    assert not goal_reached(scenario, carried)  # at the refuge, but still carried
    physics.submit("amb", Act("drop", "civ"))
    _steps(physics, 1)
    assert physics.take_events("amb")[-1] == "act drop civ ok"
    assert goal_reached(scenario, physics.snapshot())


def test_goal_objects_must_exist() -> None:
    with pytest.raises(ScenarioError, match="goal.objects"):
        parse_scenario(SCENARIO.replace('objects = ["civ"]', 'objects = ["nobody"]'))
    with pytest.raises(ScenarioError, match="goal"):
        parse_scenario(SCENARIO.replace('objects = ["civ"]', ""))
