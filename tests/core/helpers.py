"""Small agents and behaviours shared by the runtime tests."""

from __future__ import annotations

from collections.abc import Awaitable, Callable

from agentrt import ACLMessage, Agent, Behaviour, CyclicBehaviour, OneShotBehaviour


class Host(Agent):
    """An agent that adds the given behaviours in setup and records its lifecycle."""

    def __init__(self, name: str, *behaviours: Behaviour) -> None:
        super().__init__(name)
        self.initial = behaviours
        self.calls: list[str] = []

    async def setup(self) -> None:
        self.calls.append("setup")
        for b in self.initial:
            self.add_behaviour(b)

    async def takedown(self) -> None:
        self.calls.append("takedown")


class Call(OneShotBehaviour):
    """Runs one coroutine function."""

    def __init__(self, fn: Callable[[Behaviour], Awaitable[None]], name: str | None = None) -> None:
        super().__init__(name=name)
        self.fn = fn

    async def run(self) -> None:
        await self.fn(self)


class Collector(CyclicBehaviour):
    """Receives forever, keeping every message."""

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name=name)
        self.got: list[ACLMessage] = []

    async def run(self) -> None:
        msg = await self.receive()
        assert msg is not None
        self.got.append(msg)
