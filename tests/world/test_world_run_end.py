"""The end of a run: a final percept to every agent, and embodied agents end with it.

The run here ends on the action that meets the goal (a drop at the refuge), so
the answer to that action exists only in the world's final percept.
"""

from __future__ import annotations

import asyncio
import json

import pytest

from agentrt.behaviours.simple import OneShotBehaviour
from agentrt.clock import VirtualClock
from agentrt.container import Container
from world import Act, MoveTo, decode_percept, encode_action, encode_percept, parse_scenario
from world.embodied import EmbodiedAgent
from world.local import LocalWorld
from world.perspective import Percept
from world.server import RunOptions, RunSummary, WorldRunner
from world.zenoh_world import decode_acl

DELIVERY = """
[world]
dt = 0.02
sensor_rate = 10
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
position = [290, 100]
max_speed = 100
max_force = 1000
[[agents]]
name = "idle"
position = [200, 180]
sensor_rate = 1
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

DROPPED = "act drop civ ok"


class _Port:
    """Keeps every percept per agent, in order (messages and clock unused here)."""

    def __init__(self) -> None:
        self.percepts: dict[str, asyncio.Queue[Percept]] = {}

    def queue(self, agent: str) -> asyncio.Queue[Percept]:
        return self.percepts.setdefault(agent, asyncio.Queue())

    def percept(self, agent: str, payload: bytes) -> None:
        self.queue(agent).put_nowait(decode_percept(payload))

    def deliver(self, receiver: str, payload: bytes) -> None:
        raise AssertionError("no messages in these runs")

    def clock(self, payload: bytes) -> None:
        pass


def _runner(port: _Port) -> WorldRunner:
    return WorldRunner(
        parse_scenario(DELIVERY),
        scenario_text=DELIVERY,
        port=port,
        clock=VirtualClock(autojump=True),
        decode_message=decode_acl,
        options=RunOptions(speed=1.0),
    )


def _drain(port: _Port, agent: str) -> list[Percept]:
    queue = port.queue(agent)
    return [queue.get_nowait() for _ in range(queue.qsize())]


async def test_the_final_percept_reaches_every_agent_with_the_last_answer() -> None:
    port = _Port()
    runner = _runner(port)

    async def deliver() -> None:
        queue = port.queue("amb")
        await queue.get()
        runner.command("amb", encode_action(Act("pick_up", "civ")))
        runner.command("amb", encode_action(MoveTo((50.0, 100.0))))
        while (await queue.get()).position[0] > 52.0:
            pass
        runner.command("amb", encode_action(Act("drop", "civ")))

    async with asyncio.TaskGroup() as group:
        result = group.create_task(runner.run())
        group.create_task(deliver())
    summary: RunSummary = result.result()
    assert summary.goal_met
    amb, idle = _drain(port, "amb"), _drain(port, "idle")
    # The run ended on the step of the drop: only the final percept answers it.
    assert amb[-1].final and amb[-1].step == summary.steps
    assert DROPPED in amb[-1].events
    assert not any(p.final or DROPPED in p.events for p in amb[:-1])
    # Every agent gets one, off its sensor period (1 Hz: every 50 steps).
    assert idle[-1].final and idle[-1].step == summary.steps
    assert summary.steps % 50 != 0
    assert not any(p.final for p in idle[:-1])


async def test_a_stopped_run_ends_with_a_final_percept_too() -> None:
    port = _Port()
    runner = _runner(port)

    async def stop_soon() -> None:
        await port.queue("amb").get()
        await port.queue("amb").get()
        runner.stop()

    async with asyncio.TaskGroup() as group:
        result = group.create_task(runner.run())
        group.create_task(stop_soon())
    summary = result.result()
    assert summary.stopped
    for agent in ("amb", "idle"):
        last = _drain(port, agent)[-1]
        assert last.final and last.step == summary.steps


class _Deliverer(EmbodiedAgent):
    """Picks up ``civ``, drops it at the refuge, notes the answer; notes how it ends."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.notes: list[str] = []

    async def setup(self) -> None:
        await super().setup()
        self.add_behaviour(_Deliver(self))

    async def world_ended(self) -> None:
        self.notes.append("world ended")
        await super().world_ended()

    async def takedown(self) -> None:
        self.notes.append(f"takedown, ended={self.body.ended}")


class _Deliver(OneShotBehaviour):
    def __init__(self, owner: _Deliverer) -> None:
        super().__init__()
        self._owner = owner

    async def run(self) -> None:
        body = self._owner.body
        body.act("pick_up", "civ")
        body.move_to((50.0, 100.0))
        await body.wait_for(lambda p: p.position[0] <= 52.0)
        body.act("drop", "civ")
        self._owner.notes.append(await body.wait_event(lambda e: e.startswith("act drop")))
        await body.wait_for(lambda p: False)  # there is no next percept: ended by the world


async def test_an_embodied_agent_takes_in_the_final_percept_then_ends() -> None:
    world = LocalWorld(parse_scenario(DELIVERY), options=RunOptions(speed=1.0))
    agent = _Deliverer("amb")
    async with Container(platform="t", clock=VirtualClock(autojump=True)) as container:
        await container.start(agent)
        await container.start(world)
        summary = await world.wait_summary()
        await agent.wait_deleted()  # by itself: the container is still open
    assert summary.goal_met
    # The behaviour waiting on the body took the final percept in before the hook.
    assert agent.notes == [DROPPED, "world ended", "takedown, ended=True"]


def test_final_is_part_of_the_wire_format_and_checked() -> None:
    percept = Percept("amb", 7, 0.14, (1.0, 2.0), (0.0, 0.0), 0.0, events=(DROPPED,), final=True)
    assert decode_percept(encode_percept(percept)) == percept
    data = json.loads(encode_percept(percept))
    data["final"] = "yes"
    with pytest.raises(ValueError, match="final"):
        decode_percept(json.dumps(data).encode())
    del data["final"]
    with pytest.raises(ValueError, match="final"):
        decode_percept(json.dumps(data).encode())
