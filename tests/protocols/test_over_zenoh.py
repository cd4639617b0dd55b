"""Each protocol across real OS processes over zenoh on loopback (scouting off).

The initiators run here, in a container on a real clock with a
:class:`~agentrt.transport.zenoh_transport.ZenohTransport`; the responders run
in child processes started with ``agentrt agent`` (see :mod:`protoagents`).
"""

from __future__ import annotations

import asyncio
import shutil
from collections.abc import AsyncIterator, Iterator
from pathlib import Path

import pytest

from agentrt import AID, ACLMessage, Agent, Container, Performative, RealClock
from agentrt.protocols import (
    Accept,
    ContractNetInitiator,
    Decision,
    Iterate,
    ProposeInitiator,
    QueryInitiator,
    RequestInitiator,
    Round,
    SubscriptionInitiator,
)
from agentrt.transport.zenoh_transport import ZenohTransport
from tests.integration.conftest import PLATFORM, Processes, free_endpoint

pytestmark = pytest.mark.integration

P = Performative
HERE = Path(__file__).parent
TIMEOUT = 30.0  # a safety net only: every test ends as soon as the answers arrive


class Children:
    """Responder processes of one test, all ended at teardown."""

    def __init__(self, processes: Processes) -> None:
        self.processes = processes

    def start(self, name: str, cls: str, args: str = "{}") -> None:
        self.processes.agentrt(
            "agent",
            "--class",
            f"protoagents:{cls}",
            "--name",
            name,
            "--args",
            args,
            "--path",
            str(self.processes.folder),
            *self.processes.zenoh_args(),
        )


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
def children(tmp_path: Path, endpoint: str) -> Iterator[Children]:
    shutil.copy(HERE / "protoagents.py", tmp_path / "protoagents.py")
    processes = Processes(tmp_path, endpoint)
    try:
        yield Children(processes)
    finally:
        processes.cleanup()


@pytest.fixture
async def boss(endpoint: str) -> AsyncIterator[Agent]:
    transport = ZenohTransport(listen=[endpoint], platform=PLATFORM)
    try:
        async with Container(platform=PLATFORM, transport=transport, clock=RealClock()) as c:
            yield await c.start(Agent("boss"))
    finally:
        await transport.aclose()


def to(*names: str) -> tuple[AID, ...]:
    return tuple(AID(n) for n in names)


@pytest.mark.parametrize("act", [P.REQUEST, P.REQUEST_WHEN])
async def test_request(children: Children, boss: Agent, act: Performative) -> None:
    children.start("arm", "RequestAgent")
    await boss.ams.wait_joined("arm")
    ask = ACLMessage(act, receivers=to("arm"), content="grip")
    result = await RequestInitiator(ask, timeout=TIMEOUT).start(boss).result()
    assert [m.performative for m in result.agreed] == [P.AGREE]
    assert {m.protocol for m in result.informs} == {f"fipa-{act.value}"}
    assert [(m.sender, m.content) for m in result.informs] == [(AID("arm", PLATFORM), "done grip")]
    assert result.timed_out == ()


async def test_request_deadline_over_zenoh(children: Children, boss: Agent) -> None:
    children.start("mute", "SilentAgent")
    await boss.ams.wait_joined("mute")
    ask = ACLMessage(P.REQUEST, receivers=to("mute"), content="grip")
    result = await RequestInitiator(ask, timeout=0.5).start(boss).result()
    assert result.timed_out == (AID("mute", PLATFORM),)
    assert result.informs == result.agreed == ()


async def test_query(children: Children, boss: Agent) -> None:
    children.start("robot", "QueryAgent")
    await boss.ams.wait_joined("robot")
    query = ACLMessage(P.QUERY_REF, receivers=to("robot"), content="battery")
    result = await QueryInitiator(query, timeout=TIMEOUT).start(boss).result()
    assert [(m.performative, m.content) for m in result.informs] == [(P.INFORM_REF, "0.8")]


async def test_contract_net(children: Children, boss: Agent) -> None:
    for name, price in (("cheap", 3), ("dear", 9), ("mid", 5)):
        children.start(name, "BidderAgent", f'{{"price": {price}}}')
    await boss.ams.wait_joined("cheap", "dear", "mid")

    async def cheapest(round: Round) -> Decision:
        return Accept([min(round.proposals, key=lambda p: float(str(p.content)))])

    cfp = ACLMessage(P.CFP, receivers=to("cheap", "dear", "mid", "ghost"), content="move crate")
    initiator = ContractNetInitiator(cfp, timeout=TIMEOUT, decide=cheapest)
    result = await initiator.start(boss).result()
    assert len(result.rounds[0].proposals) == 3
    assert [m.sender for m in result.rounds[0].failures] == [AID("ams", PLATFORM)]  # ghost
    assert [p.sender for p in result.accepted] == [AID("cheap", PLATFORM)]
    assert [m.content for m in result.informs] == ["done by cheap"]
    assert len(result.rejected) == 2 and result.timed_out == ()


async def test_iterated_contract_net(children: Children, boss: Agent) -> None:
    for name, price in (("cheap", 3), ("dear", 9), ("mid", 5)):
        children.start(name, "BidderAgent", f'{{"price": {price}}}')
    await boss.ams.wait_joined("cheap", "dear", "mid")

    def asking(p: ACLMessage) -> float:
        return float(str(p.content))

    async def narrow_then_award(round: Round) -> Decision:
        if round.number == 1:
            return Iterate(sorted(round.proposals, key=asking)[:2], content="move two crates")
        return Accept([min(round.proposals, key=asking)])

    cfp = ACLMessage(P.CFP, receivers=to("cheap", "dear", "mid"), content="move crate")
    initiator = ContractNetInitiator(cfp, timeout=TIMEOUT, decide=narrow_then_award, iterated=True)
    result = await initiator.start(boss).result()
    first, second = result.rounds
    assert len(first.proposals) == 3
    assert {p.sender for p in second.proposals} == {AID("cheap", PLATFORM), AID("mid", PLATFORM)}
    assert [m.content for m in result.informs] == ["done by cheap"]
    assert sorted(str(p.sender) for p in result.rejected) == [f"dear@{PLATFORM}", f"mid@{PLATFORM}"]


async def test_propose(children: Children, boss: Agent) -> None:
    children.start("peer", "ProposeAgent")
    await boss.ams.wait_joined("peer")
    near = ProposeInitiator(
        ACLMessage(P.PROPOSE, receivers=to("peer"), content="near"), timeout=TIMEOUT
    )
    far = ProposeInitiator(
        ACLMessage(P.PROPOSE, receivers=to("peer"), content="far"), timeout=TIMEOUT
    )
    r1, r2 = await asyncio.gather(near.start(boss).result(), far.start(boss).result())
    assert len(r1.accepted) == 1 and r1.rejected == ()
    assert len(r2.rejected) == 1 and r2.accepted == ()


async def test_subscribe(children: Children, boss: Agent) -> None:
    children.start("robot", "PublisherAgent")
    await boss.ams.wait_joined("robot")
    three = asyncio.Event()

    class Watch(SubscriptionInitiator):
        count = 0

        async def on_inform(self, inform: ACLMessage) -> None:
            self.count += 1
            if self.count == 3:
                three.set()

    watch = Watch(ACLMessage(P.SUBSCRIBE, receivers=to("robot"), content="ticks"), timeout=TIMEOUT)
    watch.start(boss)
    await three.wait()
    await watch.cancel()
    result = await watch.result()
    assert [m.performative for m in result.agreed] == [P.AGREE]
    assert len(result.informs) >= 3
    counts = [int(str(m.content).split()[1]) for m in result.informs]
    assert counts == sorted(counts)  # in order, from one conversation
    assert result.cancelled == (AID("robot", PLATFORM),)
