"""The physics owner: ordered actions, sensors that never collide, determinism."""

from __future__ import annotations

import numpy as np

from world import Act, MoveTo, Physics, Scenario, SetVelocity, Stop, goal_reached, parse_scenario


def _run(physics: Physics, steps: int) -> list[np.ndarray]:
    out = []
    for _ in range(steps):
        physics.step()
        out.append(physics.snapshot().positions)
    return out


def test_move_to_reaches_the_destination_and_the_goal(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    physics.submit("commAgent", MoveTo((400.0, 200.0)))
    physics.submit("recAgent", MoveTo((400.0, 200.0)))
    reached = False
    for _ in range(2000):
        physics.step()
        if goal_reached(two_agents, physics.snapshot()):
            reached = True
            break
    assert reached
    snap = physics.snapshot()
    assert np.all(np.hypot(*(snap.positions - [400.0, 200.0]).T) <= 25.0)
    speeds = np.hypot(*snap.velocities.T)
    assert np.all(speeds <= two_agents.agent("commAgent").max_speed * 1.05)


def test_actions_apply_in_submission_order(two_agents: Scenario) -> None:
    last_wins = Physics(two_agents)
    last_wins.submit("commAgent", Stop())
    last_wins.submit("commAgent", SetVelocity((20.0, 0.0)))
    stopped = Physics(two_agents)
    stopped.submit("commAgent", SetVelocity((20.0, 0.0)))
    stopped.submit("commAgent", Stop())
    _run(last_wins, 50)
    _run(stopped, 50)
    assert last_wins.snapshot().velocities[0, 0] > 19.0
    assert abs(stopped.snapshot().velocities[0, 0]) < 1e-9


def test_sensor_never_collides(two_agents_text: str) -> None:
    # recAgent drives past the marker, the rock and commAgent; with and without its
    # sensor shape the trajectories are identical, and the sensor did report contacts.
    with_sensor = parse_scenario(two_agents_text)
    without = parse_scenario(two_agents_text.replace("sensor_shape = true", "sensor_shape = false"))
    runs = []
    events: tuple[str, ...] = ()
    for scenario in (with_sensor, without):
        physics = Physics(scenario)
        physics.submit("commAgent", MoveTo((300.0, 250.0)))
        physics.submit("recAgent", SetVelocity((-40.0, 0.0)))
        trajectory = _run(physics, 700)
        runs.append(np.array(trajectory))
        if scenario is with_sensor:
            events = physics.take_events("recAgent")
    assert np.array_equal(runs[0], runs[1])
    assert events == ("sensor_begin destination", "sensor_end destination")


def test_same_inputs_give_the_same_trajectory(two_agents: Scenario) -> None:
    def trajectory() -> np.ndarray:
        physics = Physics(two_agents)
        physics.submit("commAgent", MoveTo((400.0, 200.0)))
        physics.submit("recAgent", MoveTo((390.0, 210.0)))
        return np.array(_run(physics, 600))

    assert np.array_equal(trajectory(), trajectory())


def test_solid_obstacle_blocks_a_body(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    physics.submit("commAgent", MoveTo((400.0, 380.0)))  # behind the rock at y 310..350
    physics.submit("commAgent", MoveTo((60.0, 200.0)))
    physics.submit("commAgent", MoveTo((400.0, 380.0)))
    physics.step()
    physics.submit("commAgent", SetVelocity((0.0, 0.0)))
    physics.submit("commAgent", MoveTo((400.0, 380.0)))
    for _ in range(1500):
        physics.step()
        x, y = physics.snapshot().positions[0]
        assert not (380 <= x <= 420 and 310 <= y <= 350)


PICKUP = """
[world]
dt = 0.02
[[objects]]
name = "victim"
kind = "civilian"
position = [100, 100]
[[objects]]
name = "fire"
kind = "fire"
position = [300, 100]
[[actions]]
name = "pick_up"
kinds = ["civilian"]
effect = "carry"
[[actions]]
name = "drop"
kinds = ["civilian"]
effect = "drop"
[[actions]]
name = "extinguish"
kinds = ["fire"]
effect = "remove"
reach = 200
[[agents]]
name = "medic"
position = [95, 100]
"""


def test_scenario_actions_carry_drop_and_remove() -> None:
    physics = Physics(parse_scenario(PICKUP))
    physics.submit("medic", Act("pick_up", "fire"))
    physics.submit("medic", Act("pick_up", "victim"))
    physics.submit("medic", Act("teleport", "victim"))
    physics.step()
    assert physics.take_events("medic") == (
        "act pick_up fire failed: wrong kind fire",
        "act pick_up victim ok",
        "act teleport victim failed: unknown action",
    )
    physics.submit("medic", MoveTo((200.0, 100.0)))
    for _ in range(400):
        physics.step()
    snap = physics.snapshot()
    carried = snap.object_positions[snap.objects.index("victim")]
    assert np.allclose(carried, snap.positions[0])
    physics.submit("medic", Act("drop", "victim"))
    physics.submit("medic", Act("extinguish", "fire"))
    physics.step()
    assert physics.take_events("medic") == ("act drop victim ok", "act extinguish fire ok")
    snap = physics.snapshot()
    assert snap.objects == ("victim",)
    assert abs(snap.object_positions[0, 0] - 200.0) < 2.0


def test_current_drags_an_idle_body() -> None:
    scenario = parse_scenario(
        '[forces]\ncurrent = [5, 0]\ndrag = 2.0\n[[agents]]\nname = "buoy"\nposition = [100, 100]\n'
    )
    physics = Physics(scenario)
    _run(physics, 300)
    vx, vy = physics.snapshot().velocities[0]
    assert abs(vx - 5.0) < 0.1 and abs(vy) < 1e-9
