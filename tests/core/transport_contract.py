"""The behaviour every Transport must show, as tests any transport can reuse.

Subclass :class:`TransportContract` in a test module and give it a
``transports`` fixture that yields two transports reaching one platform
(``"p"``), e.g. two zenoh sessions on loopback, or one in-memory transport
twice. The tests only wait on events the contract promises (deliveries,
directory events), so eventually consistent transports pass them too.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable

import pytest

from agentrt import AID, ACLMessage, AgentState, Performative, Service
from agentrt.transport import (
    AgentNameInUseError,
    AMSEntry,
    AMSEvent,
    AMSEventKind,
    EndOfStream,
    Subscription,
    Transport,
)

A = AID("contract-a", "p")
B = AID("contract-b", "p")
GHOST = AID("contract-ghost", "p")

Pair = tuple[Transport, Transport]


class _Inbox:
    """A deliver callback that can be awaited."""

    def __init__(self) -> None:
        self.got: list[ACLMessage] = []
        self._changed = asyncio.Event()

    def __call__(self, msg: ACLMessage) -> None:
        self.got.append(msg)
        self._changed.set()

    async def wait_for(self, count: int) -> list[ACLMessage]:
        while len(self.got) < count:
            self._changed.clear()
            await self._changed.wait()
        return self.got


async def _join(transport: Transport, aid: AID, inbox: _Inbox, container: str) -> None:
    await transport.ams.register(AMSEntry(aid, AgentState.ACTIVE, container))
    await transport.bind(aid, inbox)


async def _next_for(sub: Subscription[AMSEvent], predicate: Callable[[AMSEvent], bool]) -> None:
    """Read events until one satisfies ``predicate``."""
    while not predicate(await sub.receive()):
        pass


class TransportContract:
    """The contract of :class:`agentrt.transport.Transport` (see its module docstring)."""

    async def test_messages_between_a_pair_arrive_in_order(self, transports: Pair) -> None:
        left, right = transports
        events = await right.ams.subscribe()
        inbox = _Inbox()
        await _join(right, B, inbox, "right")
        await _join(left, A, _Inbox(), "left")
        msgs = [
            ACLMessage(Performative.INFORM, sender=A, receivers=(B,), content=str(i))
            for i in range(50)
        ]
        for msg in msgs:
            assert await left.send(msg) == ()
        assert await inbox.wait_for(50) == msgs
        await events.aclose()

    async def test_send_reports_receivers_with_no_live_inbox(self, transports: Pair) -> None:
        left, right = transports
        inbox = _Inbox()
        await _join(right, B, inbox, "right")
        await _join(left, A, _Inbox(), "left")
        msg = ACLMessage(Performative.REQUEST, sender=A, receivers=(GHOST, B))
        assert await left.send(msg) == (GHOST,)
        assert await inbox.wait_for(1) == [msg]

    async def test_a_live_name_is_refused_platform_wide(self, transports: Pair) -> None:
        left, right = transports
        joined = await right.ams.subscribe()
        await _join(left, A, _Inbox(), "left")
        await _next_for(joined, lambda e: e.kind is AMSEventKind.JOINED and e.entry.aid == A)
        with pytest.raises(AgentNameInUseError):
            await right.ams.register(AMSEntry(A, AgentState.ACTIVE, "right"))
        await joined.aclose()

    async def test_white_pages_search_and_events(self, transports: Pair) -> None:
        left, right = transports
        events = await right.ams.subscribe()
        await _join(left, A, _Inbox(), "left")
        await _next_for(events, lambda e: e.kind is AMSEventKind.JOINED and e.entry.aid == A)
        assert [e.container for e in await right.ams.search(aid=A)] == ["left"]
        await left.ams.modify(AMSEntry(A, AgentState.SUSPENDED, "left"))
        await _next_for(
            events,
            lambda e: (
                e.kind is AMSEventKind.STATE_CHANGED and e.entry.state is AgentState.SUSPENDED
            ),
        )
        assert [e.aid for e in await right.ams.search(state=AgentState.SUSPENDED)] == [A]
        await left.unbind(A)
        await left.ams.deregister(A)
        await _next_for(events, lambda e: e.kind is AMSEventKind.LEFT and e.entry.aid == A)
        assert await right.ams.search(aid=A) == []
        await events.aclose()

    async def test_yellow_pages_register_search_subscribe(self, transports: Pair) -> None:
        left, right = transports
        offers = await right.df.subscribe(type="contract-transport", properties={"size": "big"})
        await _join(left, A, _Inbox(), "left")
        truck = Service(type="contract-transport", name="truck", properties={"size": "big"})
        await left.df.register(A, Service(type="contract-transport", name="van"))
        await left.df.register(A, truck)
        arrived = await offers.receive()
        assert (arrived.aid, arrived.service) == (A, truck)
        found = await right.df.search(type="contract-transport", properties={"size": "big"})
        assert [(e.aid, e.service.name) for e in found] == [(A, "truck")]
        await left.df.deregister(A)
        await offers.aclose()

    async def test_closing_ends_subscriptions(self, transports: Pair) -> None:
        left, _ = transports
        events = await left.ams.subscribe()
        await left.aclose()
        await left.aclose()  # idempotent
        with pytest.raises(EndOfStream):
            await events.receive()
