"""ZenohTransport against the core's Transport contract, two sessions on loopback."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator

import pytest

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.state import AgentState
from agentrt.transport import (
    AgentNameInUseError,
    AMSEntry,
    AMSEventKind,
    DFEntry,
    EndOfStream,
    Service,
    TransportClosedError,
    directory,
)
from agentrt.transport.zenoh_keys import PlatformKeys
from agentrt.transport.zenoh_transport import ZenohTransport


@pytest.fixture
async def pair(endpoint: str) -> AsyncIterator[tuple[ZenohTransport, ZenohTransport]]:
    first = ZenohTransport(listen=[endpoint], platform="t")
    second = ZenohTransport(listen=["tcp/127.0.0.1:0"], connect=[endpoint], platform="t")
    try:
        await first.open()
        await second.open()
        yield first, second
    finally:
        await second.aclose()
        await first.aclose()


def aid(name: str) -> AID:
    return AID(name, "t")


async def join(transport: ZenohTransport, name: str, container: str) -> asyncio.Queue[ACLMessage]:
    """Register and bind ``name``; return the queue its messages land in."""
    inbox: asyncio.Queue[ACLMessage] = asyncio.Queue()
    await transport.ams.register(AMSEntry(aid(name), AgentState.ACTIVE, container))
    await transport.bind(aid(name), inbox.put_nowait)
    return inbox


async def wait_joined(transport: ZenohTransport, *names: str) -> None:
    """Wait until ``transport`` has seen every name join (event-driven)."""
    await directory.wait_joined(transport.ams, names)


def request(sender: str, *receivers: str, content: str = "ping") -> ACLMessage:
    return ACLMessage(
        Performative.REQUEST,
        sender=aid(sender),
        receivers=tuple(aid(r) for r in receivers),
        content=content,
        conversation_id="c1",
        reply_with="r1",
    )


async def test_request_and_reply_between_two_transports(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    alice = await join(first, "alice", "c1")
    bob = await join(second, "bob", "c2")
    await wait_joined(first, "bob")
    assert await first.send(request("alice", "bob")) == ()
    got = await bob.get()
    assert got == request("alice", "bob")
    assert await second.send(got.create_reply(Performative.INFORM, "pong", sender=aid("bob"))) == ()
    answer = await alice.get()
    assert (answer.performative, answer.content, answer.in_reply_to) == (
        Performative.INFORM,
        "pong",
        "r1",
    )


async def test_multiple_receivers_and_an_unknown_one(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    await join(first, "a", "c1")
    b = await join(second, "b", "c2")
    c = await join(second, "c", "c2")
    await wait_joined(first, "b", "c")
    missing = await first.send(request("a", "b", "ghost", "c"))
    assert missing == (aid("ghost"),)
    assert (await b.get()).content == (await c.get()).content == "ping"
    assert first.statistics().undeliverable == 1


async def test_garbage_on_an_inbox_is_counted_and_good_messages_around_it_arrive(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    await join(first, "a", "c1")
    b = await join(second, "b", "c2")
    await wait_joined(first, "b")
    link = await first._get_link(None)
    inbox_key = link.keys.inbox("b")
    await first.send(request("a", "b", content="before"))
    for garbage in (b"\x00\xff\x13", b'{"v": 1, "performative": "req', b'{"v": 99}'):
        link.put(inbox_key, garbage)
    await first.send(request("a", "b", content="after"))
    assert (await b.get()).content == "before"
    assert (await b.get()).content == "after"
    assert second.statistics().undecodable == 3


async def test_a_live_name_is_refused_across_processes_with_its_container(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    await join(first, "solo", "c1")
    await wait_joined(second, "solo")
    with pytest.raises(AgentNameInUseError, match="in container 'c1'"):
        await second.ams.register(AMSEntry(aid("solo"), AgentState.ACTIVE, "c2"))


async def test_ams_views_agree_and_events_follow_changes(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    events = await second.ams.subscribe()
    await join(first, "x", "c1")
    await join(second, "y", "c2")
    joined = {(await events.receive()).entry.aid.name for _ in range(2)}
    assert joined == {"x", "y"}
    assert await first.ams.search() == await second.ams.search()
    assert [e.aid.name for e in await second.ams.search(container="c1")] == ["x"]

    await first.ams.modify(AMSEntry(aid("x"), AgentState.SUSPENDED, "c1"))
    event = await events.receive()
    assert (event.kind, event.entry.state) == (AMSEventKind.STATE_CHANGED, AgentState.SUSPENDED)
    assert [e.aid.name for e in await second.ams.search(state=AgentState.SUSPENDED)] == ["x"]

    await first.ams.deregister(aid("x"))
    event = await events.receive()
    assert (event.kind, event.entry.aid) == (AMSEventKind.LEFT, aid("x"))
    assert [e.aid.name for e in await second.ams.search()] == ["y"]
    await events.aclose()


async def test_df_register_search_subscribe_and_deregister(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    new = await second.df.subscribe("transport", {"zone": "north"})
    await join(first, "truck", "c1")
    sedan = Service("transport", "sedan", {"zone": "south"})
    van = Service("transport", "van", {"zone": "north", "size": "l"})
    await first.df.register(aid("truck"), sedan)
    await first.df.register(aid("truck"), van)
    assert await new.receive() == DFEntry(aid("truck"), van)

    found = await second.df.search("transport", {"zone": "north"})
    assert found == [DFEntry(aid("truck"), van)]
    assert len(await second.df.search()) == 2

    await first.df.deregister(aid("truck"), "van")
    assert await second.df.search("transport", {"zone": "north"}) == []
    await first.ams.deregister(aid("truck"))
    assert await second.df.search() == []
    await new.aclose()


async def test_df_register_needs_the_agent_registered_here(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, _ = pair
    with pytest.raises(KeyError, match="not registered in this container"):
        await first.df.register(aid("nobody"), Service("t", "n"))


async def test_radio_mode_sends_once_to_the_senders_outbox(endpoint: str) -> None:
    radio = ZenohTransport(listen=[endpoint], platform="t", radio=True)
    plain = ZenohTransport(listen=["tcp/127.0.0.1:0"], connect=[endpoint], platform="t")
    try:
        await radio.open()
        await plain.open()
        link = await plain._get_link(None)
        outbox = link.subscribe(link.keys.all("outbox"))
        await join(radio, "robot", "c1")
        b = await join(plain, "b", "c2")
        c = await join(plain, "c", "c2")
        await wait_joined(radio, "b", "c")
        await radio.send(request("robot", "b", "c"))
        sample = await outbox.get()
        assert sample.key == "agentrt/t/outbox/robot"
        assert b.empty() and c.empty()
        assert radio.statistics().sent == 1
    finally:
        await plain.aclose()
        await radio.aclose()


async def test_closing_ends_subscriptions_and_refuses_work(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, _ = pair
    events = await first.ams.subscribe()
    await first.aclose()
    await first.aclose()
    with pytest.raises(EndOfStream):
        await events.receive()
    with pytest.raises(TransportClosedError):
        await first.send(request("a", "b"))


async def test_the_publisher_to_an_agent_that_left_is_undeclared_and_redeclared_on_rejoin(
    pair: tuple[ZenohTransport, ZenohTransport],
) -> None:
    first, second = pair
    alice = await join(first, "alice", "c1")
    bob = await join(second, "bob", "c2")
    await wait_joined(first, "bob")
    bob_inbox = PlatformKeys("t").inbox("bob")
    await first.send(request("alice", "bob"))
    assert (await bob.get()).content == "ping"
    assert bob_inbox in first.publisher_keys()

    events = await first.ams.subscribe()
    try:
        await second.unbind(aid("bob"))
        await second.ams.deregister(aid("bob"))
        while True:
            event = await events.receive()
            if event.kind is AMSEventKind.LEFT and event.entry.aid.name == "bob":
                break
    finally:
        await events.aclose()
    assert bob_inbox not in first.publisher_keys()
    assert await first.send(request("alice", "bob")) == (aid("bob"),)

    bob = await join(second, "bob", "c2")
    await wait_joined(first, "bob")
    await first.send(request("alice", "bob", content="again"))
    assert (await bob.get()).content == "again"
    assert bob_inbox in first.publisher_keys()
    assert alice.empty()


async def test_a_client_refuses_a_name_live_before_it_joined_without_settling(
    endpoint: str,
) -> None:
    # Clients skip the settle, so right after opening their view may not hold the
    # agents already live; the name check asks the router instead.
    router = ZenohTransport(listen=[endpoint], mode="router", platform="t")
    first = ZenohTransport(connect=[endpoint], mode="client", platform="t")
    late = ZenohTransport(connect=[endpoint], mode="client", platform="t")
    try:
        await router.open()
        await join(first, "solo", "c1")
        await router.ams.wait_live({"solo"})  # the router has the token: "solo" is live
        await late.open()
        with pytest.raises(AgentNameInUseError, match="in container 'c1'"):
            await late.ams.register(AMSEntry(aid("solo"), AgentState.ACTIVE, "c2"))
        await late.ams.register(AMSEntry(aid("other"), AgentState.ACTIVE, "c2"))
    finally:
        await late.aclose()
        await first.aclose()
        await router.aclose()
