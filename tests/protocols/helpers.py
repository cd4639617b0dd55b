"""Agents and behaviours shared by the protocol tests."""

from __future__ import annotations

from collections.abc import Awaitable, Callable

from agentrt import AID, ACLMessage, Agent, Container, CyclicBehaviour, Performative

P = Performative


class Recorder(CyclicBehaviour):
    """Keeps every message it receives (the agent's unrouted ones)."""

    def __init__(self) -> None:
        super().__init__()
        self.got: list[ACLMessage] = []

    async def run(self) -> None:
        msg = await self.receive()
        assert msg is not None
        self.got.append(msg)


class Scripted(CyclicBehaviour):
    """Answers every unrouted message with whatever ``answer`` sends: a hand-written peer."""

    def __init__(self, answer: Callable[[Scripted, ACLMessage], Awaitable[None]]) -> None:
        super().__init__()
        self.answer = answer
        self.got: list[ACLMessage] = []

    async def run(self) -> None:
        msg = await self.receive()
        assert msg is not None
        self.got.append(msg)
        await self.answer(self, msg)


async def agent(container: Container, name: str) -> Agent:
    """A started agent with no behaviours (a silent peer: it never answers)."""
    return await container.start(Agent(name))


def aid(name: str) -> AID:
    """The full AID of ``name`` on the test platform."""
    return AID(name, "test")


def senders(messages: tuple[ACLMessage, ...]) -> list[str]:
    """The local names of the senders of ``messages``, in order."""
    return [m.sender.name for m in messages if m.sender is not None]
