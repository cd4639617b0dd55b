"""EmbodiedAgent in one process: its behaviours run on the world's simulated time."""

from __future__ import annotations

from agentrt.behaviours.simple import CyclicBehaviour
from agentrt.behaviours.timed import TickerBehaviour
from agentrt.clock import VirtualClock
from agentrt.container import Container
from world import Scenario
from world.body import PerceptReader
from world.embodied import EmbodiedAgent
from world.local import LocalWorld
from world.server import RunOptions


class _Ticks(TickerBehaviour):
    def __init__(self, seen: list[float]) -> None:
        super().__init__(period=0.5)
        self.seen = seen

    async def on_tick(self) -> None:
        self.seen.append(self.clock.now())


class _Ticker(EmbodiedAgent):
    def __init__(self, name: str, seen: list[float]) -> None:
        super().__init__(name)
        self.seen = seen

    async def setup(self) -> None:
        await super().setup()
        self.add_behaviour(_Ticks(self.seen))
        self.body.move_to((400.0, 200.0))


async def test_embodied_agent_moves_and_ticks_on_world_time(two_agents_text: str) -> None:
    from world import parse_scenario

    scenario: Scenario = parse_scenario(
        two_agents_text.replace("dt = 0.02", "dt = 0.02\nmax_time = 3")
    )
    seen: list[float] = []
    container_clock = VirtualClock(autojump=True)
    world = LocalWorld(scenario, options=RunOptions(speed=0.5))  # half real time
    async with Container(platform="t", clock=container_clock) as container:
        agent = await container.start(_Ticker("commAgent", seen))
        await container.start(world)
        summary = await world.wait_summary()
        assert agent.clock is agent.world_clock
    assert summary.time == 3.0
    # Ticks every 0.5 s of world time (first one period after start), each seen at
    # the first percept at or after its deadline (20 Hz percepts: 0.04 s apart).
    assert len(seen) == 5
    for k, now in enumerate(seen, start=1):
        assert 0.5 * k <= now < 0.5 * k + 0.05
    # At speed 0.5 the container's clock ran twice as long as world time (the run
    # ends right after its last step, without pacing it).
    assert container_clock.now() == 2 * (summary.time - 0.02)
    assert summary.positions["commAgent"][0] > 150.0


class _Reads(CyclicBehaviour):
    def __init__(self, reader: PerceptReader, steps: list[int]) -> None:
        super().__init__()
        self._reader = reader
        self.steps = steps

    async def run(self) -> None:
        self.steps.append((await self._reader.next()).step)


class _TwoReaders(EmbodiedAgent):
    def __init__(self, name: str) -> None:
        super().__init__(name, sync=True)
        self.steps: tuple[list[int], list[int]] = ([], [])

    async def setup(self) -> None:
        await super().setup()
        # Readers opened before the first percept: in sync mode neither misses one.
        for steps in self.steps:
            self.add_behaviour(_Reads(self.body.reader(), steps))


async def test_two_behaviours_of_one_agent_each_see_every_percept(two_agents_text: str) -> None:
    from world import parse_scenario

    scenario = parse_scenario(two_agents_text.replace("dt = 0.02", "dt = 0.02\nmax_time = 1"))
    world = LocalWorld(scenario, options=RunOptions(speed=0, sync=True, think_time=30.0))
    agents = [_TwoReaders("commAgent"), _TwoReaders("recAgent")]
    async with Container(platform="t", clock=VirtualClock(autojump=True)) as container:
        for agent in agents:
            await container.start(agent)
        await container.start(world)
        summary = await world.wait_summary()
        for agent in agents:
            await agent.wait_deleted()  # by itself, once its behaviours took the final percept
    assert summary.steps == 50
    # 20 Hz sensors at dt 0.02 s: a percept every 2 steps, then the final one.
    every = [*range(0, 50, 2), 50]
    for agent in agents:
        assert agent.steps == (every, every)
