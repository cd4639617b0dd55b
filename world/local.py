"""The world as an agent in the same container: single-process runs and tests.

:class:`LocalWorld` hosts a :class:`~world.server.WorldRunner` as agent ``world``
next to the embodied agents in one :class:`agentrt.Container`, on the
container's clock (a :class:`agentrt.VirtualClock` makes a run as fast as the
CPU allows and exactly repeatable). Body commands and percepts travel as the
same ACL messages as across processes, so agents cannot tell the difference,
except that in one process with the in-memory transport, messages between agents
go directly and are not gated by comm range: use the zenoh world for that.
"""

from __future__ import annotations

import asyncio

from agentrt.acl import codec
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.agent import Agent
from agentrt.behaviours.simple import CyclicBehaviour, OneShotBehaviour
from agentrt.transport.directory import AMSEventKind
from world.scenario import Scenario
from world.server import PERCEPT_ONTOLOGY, WORLD_AGENT, RunOptions, RunSummary, WorldRunner
from world.zenoh_world import decode_acl

__all__ = ["LocalWorld"]


class LocalWorld(Agent):
    """Agent ``world`` running ``scenario`` in this container.

    :attr:`summary` is set when the run ends; :meth:`wait_summary` waits for it.
    The agent deletes itself at the end of the run, once the final percepts are
    sent.
    """

    def __init__(
        self, scenario: Scenario, *, scenario_text: str = "", options: RunOptions | None = None
    ) -> None:
        super().__init__(WORLD_AGENT)
        self._scenario = scenario
        self._text = scenario_text
        self._options = options if options is not None else RunOptions()
        self._outgoing: asyncio.Queue[tuple[str, bytes]] = asyncio.Queue()
        self._done = asyncio.Event()
        self.summary: RunSummary | None = None
        """The run's summary once it has ended."""

    async def setup(self) -> None:
        """Start the run, the percept sender and the command relay."""
        runner = WorldRunner(
            self._scenario,
            scenario_text=self._text,
            port=_QueuePort(self._outgoing),
            clock=self.clock,
            decode_message=decode_acl,
            options=self._options,
        )
        live: set[str] = set()
        self.add_behaviour(_Run(self, runner, self._outgoing))
        self.add_behaviour(_Relay(runner))
        self.add_behaviour(_TrackLive(live))
        self.add_behaviour(_SendPercepts(self._outgoing, live))

    async def wait_summary(self) -> RunSummary:
        """Wait until the run has ended and return its summary."""
        await self._done.wait()
        assert self.summary is not None
        return self.summary

    def _finish(self, summary: RunSummary) -> None:
        self.summary = summary
        self._done.set()


class _QueuePort:
    def __init__(self, queue: asyncio.Queue[tuple[str, bytes]]) -> None:
        self._queue = queue

    def percept(self, agent: str, payload: bytes) -> None:
        self._queue.put_nowait((agent, payload))

    def deliver(self, receiver: str, payload: bytes) -> None:
        """Unused: in one process, agents' messages do not pass through the world."""

    def clock(self, payload: bytes) -> None:
        """Unused: agents read time from their container's clock."""


class _Run(OneShotBehaviour):
    def __init__(
        self, world: LocalWorld, runner: WorldRunner, outgoing: asyncio.Queue[tuple[str, bytes]]
    ) -> None:
        super().__init__(name="world-run")
        self._world = world
        self._runner = runner
        self._outgoing = outgoing

    async def run(self) -> None:
        try:
            self._world._finish(await self._runner.run())
        finally:
            self._runner.stop()
        await self._outgoing.join()  # the final percepts are out
        await self._world.delete()


class _Relay(CyclicBehaviour):
    """Every message to ``world`` is a body command (or stray traffic the runner drops)."""

    def __init__(self, runner: WorldRunner) -> None:
        super().__init__(name="world-relay")
        self._runner = runner

    async def run(self) -> None:
        message = await self.receive()
        if message is not None and message.sender is not None:
            self._runner.outgoing(message.sender.name, codec.dumps(message))


class _TrackLive(OneShotBehaviour):
    """Keeps the set of live agents from the white pages (percepts go only to them)."""

    def __init__(self, live: set[str]) -> None:
        super().__init__(name="world-live-agents")
        self._live = live

    async def run(self) -> None:
        async with await self.agent.ams.subscribe() as events:
            self._live.update(entry.aid.name for entry in await self.agent.ams.search())
            async for event in events:
                if event.kind is AMSEventKind.LEFT:
                    self._live.discard(event.entry.aid.name)
                else:
                    self._live.add(event.entry.aid.name)


class _SendPercepts(CyclicBehaviour):
    def __init__(self, queue: asyncio.Queue[tuple[str, bytes]], live: set[str]) -> None:
        super().__init__(name="world-percepts")
        self._queue = queue
        self._live = live

    async def run(self) -> None:
        agent, payload = await self._queue.get()
        try:
            if agent not in self._live:
                return  # no such agent (yet): a real world's percept would go unheard too
            await self.send(
                ACLMessage(
                    Performative.INFORM,
                    receivers=(AID(agent),),
                    content=payload.decode(),
                    language="json",
                    ontology=PERCEPT_ONTOLOGY,
                )
            )
        finally:
            self._queue.task_done()
