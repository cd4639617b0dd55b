"""Containers: hosting, waiting, shutdown, shared transports, and 10,000 agents."""

from __future__ import annotations

import asyncio

import pytest

from agentrt import (
    AID,
    ACLMessage,
    Agent,
    AgentStateError,
    Container,
    MessageTemplate,
    OneShotBehaviour,
    Performative,
    VirtualClock,
)
from agentrt.transport import InMemoryTransport, TransportClosedError
from tests.core.helpers import Collector, Host


async def test_wait_returns_when_every_agent_is_deleted(clock: VirtualClock) -> None:
    class Quit(OneShotBehaviour):
        def __init__(self, after: float) -> None:
            super().__init__()
            self.after = after

        async def run(self) -> None:
            await self.sleep(self.after)
            await self.agent.delete()

    async with Container(clock=clock) as container:
        agents = [await container.start(Host(f"a{i}", Quit(float(i)))) for i in range(1, 4)]
        await container.wait()
        assert clock.now() == 3.0
        assert all(a.calls == ["setup", "takedown"] for a in agents)
        assert dict(container.agents) == {}


async def test_leaving_the_block_deletes_live_agents_and_closes_its_own_transport(
    clock: VirtualClock,
) -> None:
    async with Container(clock=clock) as container:
        agent = await container.start(Host("a", Collector()))
        transport = container.transport
    assert agent.calls == ["setup", "takedown"]
    assert isinstance(transport, InMemoryTransport)
    with pytest.raises(TransportClosedError):
        await transport.send(ACLMessage(Performative.INFORM, sender=agent.aid))
    with pytest.raises(AgentStateError, match="not open"):
        await container.start(Agent("late"))


async def test_an_error_in_the_block_still_shuts_down_cleanly(clock: VirtualClock) -> None:
    agent = Host("a", Collector())
    with pytest.raises(KeyError):
        async with Container(clock=clock) as container:
            await container.start(agent)
            raise KeyError("user bug")
    assert agent.calls == ["setup", "takedown"]


async def test_containers_sharing_a_transport_form_one_platform(clock: VirtualClock) -> None:
    transport = InMemoryTransport()
    sink = Collector()
    async with (
        Container("p", transport=transport, clock=clock, name="left") as left,
        Container("p", transport=transport, clock=clock, name="right") as right,
    ):
        await left.start(Host("sink", sink))
        talker = await right.start(Agent("talker"))
        await talker.send(ACLMessage(Performative.INFORM, receivers=(AID("sink"),), content="x"))
        assert [e.container for e in await talker.ams.search(aid="sink")] == ["left"]
        await clock.sleep(1.0)
    assert [m.content for m in sink.got] == ["x"]
    assert await transport.ams.search() == []  # everyone left the white pages
    await transport.aclose()  # the caller owns a transport it passed in


class RingMember(OneShotBehaviour):
    """Asks the next agent on the ring and answers the previous one."""

    def __init__(self, next_name: str) -> None:
        super().__init__()
        self.next_name = next_name
        self.answered_by: AID | None = None
        self.asked_by: AID | None = None

    async def run(self) -> None:
        await self.sleep(1.0)  # every agent is started at virtual time 0
        await self.send(
            ACLMessage(
                Performative.REQUEST,
                receivers=(AID(self.next_name),),
                content="who are you",
                reply_with=self.agent.name,
            )
        )
        replied = False
        while self.asked_by is None or not replied:
            msg = await self.receive()
            assert msg is not None
            if msg.performative is Performative.REQUEST:
                self.asked_by = msg.sender
                await self.send(msg.create_reply(Performative.INFORM, content=self.agent.name))
            else:
                assert msg.in_reply_to == self.agent.name
                self.answered_by = msg.sender
                replied = True


async def test_ten_thousand_agents_in_one_container_exchange_messages(
    clock: VirtualClock,
) -> None:
    n = 10_000
    members = [RingMember(f"r{(i + 1) % n}") for i in range(n)]
    async with Container("ring", clock=clock) as container:
        for i, member in enumerate(members):
            agent = Agent(f"r{i}")
            agent.add_behaviour(member, MessageTemplate.any())
            await container.start(agent)
        assert len(container.agents) == n
        assert clock.now() == 0.0
        await asyncio.gather(*(m.wait_ended() for m in members))
        assert clock.now() == 1.0
        for i, member in enumerate(members):
            assert member.answered_by == AID(f"r{(i + 1) % n}", "ring")
            assert member.asked_by == AID(f"r{(i - 1) % n}", "ring")
        stats = [container.agents[f"r{i}"].mailbox_statistics() for i in range(n)]
        assert sum(s.received for s in stats) == 2 * n
        assert sum(s.dropped for s in stats) == 0
