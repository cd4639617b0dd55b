"""The in-memory transport, white pages, yellow pages and subscriptions."""

from __future__ import annotations

import pytest

from agentrt.acl import AID, ACLMessage, Performative
from agentrt.state import AgentState
from agentrt.transport import (
    AgentNameInUseError,
    AMSEntry,
    AMSEventKind,
    ClosedResourceError,
    EndOfStream,
    InMemoryTransport,
    Service,
    Subscription,
    TransportClosedError,
    undeliverable,
)

A = AID("a", "p")
B = AID("b", "p")
GHOST = AID("ghost", "p")


async def test_send_delivers_in_order_and_reports_missing_receivers() -> None:
    transport = InMemoryTransport()
    got: list[ACLMessage] = []
    await transport.bind(B, got.append)
    msgs = [
        ACLMessage(Performative.INFORM, sender=A, receivers=(B, GHOST), content=str(i))
        for i in range(3)
    ]
    for msg in msgs:
        assert await transport.send(msg) == (GHOST,)
    assert got == msgs
    await transport.unbind(B)
    assert await transport.send(msgs[0]) == (B, GHOST)
    await transport.aclose()
    with pytest.raises(TransportClosedError):
        await transport.send(msgs[0])


async def test_binding_a_bound_name_is_refused() -> None:
    transport = InMemoryTransport()
    await transport.bind(A, lambda m: None)
    with pytest.raises(AgentNameInUseError, match="a@p"):
        await transport.bind(A, lambda m: None)


def test_undeliverable_is_a_fipa_failure_from_the_ams() -> None:
    msg = ACLMessage(
        Performative.REQUEST, sender=A, receivers=(GHOST,), conversation_id="c", reply_with="r"
    )
    failure = undeliverable(msg, GHOST)
    assert failure.performative is Performative.FAILURE
    assert failure.sender == AID("ams", "p") and failure.receivers == (A,)
    assert (failure.conversation_id, failure.in_reply_to) == ("c", "r")
    assert isinstance(failure.content, str) and "ghost@p" in failure.content


async def test_white_pages_register_refuse_search_and_events() -> None:
    transport = InMemoryTransport()
    ams = transport.ams
    events = await ams.subscribe()
    await ams.register(AMSEntry(A, AgentState.ACTIVE, "c1"))
    await ams.register(AMSEntry(B, AgentState.ACTIVE, "c2"))
    with pytest.raises(AgentNameInUseError, match="c1"):
        await ams.register(AMSEntry(A, AgentState.ACTIVE, "c3"))
    await ams.modify(AMSEntry(B, AgentState.SUSPENDED, "c2"))
    assert [e.aid for e in await ams.search()] == [A, B]
    assert [e.aid for e in await ams.search(state=AgentState.SUSPENDED)] == [B]
    assert [e.aid for e in await ams.search(container="c1")] == [A]
    assert [e.aid for e in await ams.search(aid=B, container="c1")] == []
    await ams.deregister(A)
    await ams.deregister(A)
    kinds = [(await events.receive()).kind for _ in range(4)]
    assert kinds == [
        AMSEventKind.JOINED,
        AMSEventKind.JOINED,
        AMSEventKind.STATE_CHANGED,
        AMSEventKind.LEFT,
    ]
    assert events.receive_nowait() is None
    with pytest.raises(KeyError):
        await ams.modify(AMSEntry(A, AgentState.ACTIVE, "c1"))
    await transport.aclose()
    with pytest.raises(EndOfStream):
        await events.receive()


async def test_yellow_pages_register_replace_search_subscribe() -> None:
    df = InMemoryTransport().df
    new_movers = await df.subscribe(type="transport", properties={"size": "big"})
    await df.register(A, Service(type="transport", name="truck", properties={"size": "big"}))
    await df.register(A, Service(type="transport", name="van", properties={"size": "small"}))
    await df.register(B, Service(type="repair", name="fix"))
    await df.register(A, Service(type="transport", name="van", properties={"size": "big"}))
    found = await df.search(type="transport", properties={"size": "big"})
    assert [(e.aid, e.service.name) for e in found] == [(A, "truck"), (A, "van")]
    assert len(await df.search()) == 3
    assert [e.service.name for e in await df.search(type="repair")] == ["fix"]
    assert [(await new_movers.receive()).service.name for _ in range(2)] == ["truck", "van"]
    assert new_movers.receive_nowait() is None
    await df.deregister(A, "truck")
    assert [e.service.name for e in await df.search(type="transport")] == ["van"]
    await df.deregister(A)
    assert [e.aid for e in await df.search()] == [B]
    await new_movers.aclose()
    with pytest.raises(ClosedResourceError):
        new_movers.receive_nowait()


async def test_subscription_drops_oldest_when_full_and_counts_it() -> None:
    sub: Subscription[int] = Subscription(capacity=2)
    for i in range(5):
        sub.push(i)
    stats = sub.statistics()
    assert (stats.queued, stats.received, stats.dropped) == (2, 5, 3)
    sub.end()
    assert [i async for i in sub] == [3, 4]
