"""Two real zenoh sessions on loopback: hosting, presence, inboxes, queries, closing."""

from __future__ import annotations

import pytest

from agentrt.transport.zenoh_link import (
    AgentAlreadyLiveError,
    LinkClosedError,
    LinkState,
    Presence,
    PresenceStream,
    ZenohLink,
)


async def wait_for(presence: PresenceStream, event: Presence) -> None:
    while await presence.get() != event:
        pass


async def test_an_agent_hosted_on_one_link_is_live_and_reachable_from_the_other(
    link_pair: tuple[ZenohLink, ZenohLink],
) -> None:
    host, other = link_pair
    presence = other.watch_presence()
    agent = await host.host("echo", lambda: b'{"state": "active"}')
    await wait_for(presence, Presence("echo", joined=True))

    assert await other.live_agents() == ["echo"]
    assert await other.is_live("echo")
    assert not await other.is_live("nobody")

    other.put(other.keys.inbox("echo"), b"hello")
    sample = await agent.inbox.get()
    assert (sample.key, sample.payload) == ("agentrt/t/inbox/echo", b"hello")

    [description] = await other.query(other.keys.all("ams"))
    assert description.payload == b'{"state": "active"}'
    agent.set_registrations(b'[{"type": "echo"}]')
    [registrations] = await other.query(other.keys.df("echo"))
    assert registrations.payload == b'[{"type": "echo"}]'

    host.unhost("echo")
    await wait_for(presence, Presence("echo", joined=False))
    assert await other.live_agents() == []
    await presence.aclose()


async def test_a_name_hosted_here_twice_is_refused(
    link_pair: tuple[ZenohLink, ZenohLink],
) -> None:
    first, _ = link_pair
    await first.host("solo", lambda: b"{}")
    with pytest.raises(AgentAlreadyLiveError, match="'solo' is already live on platform 't'"):
        await first.host("solo", lambda: b"{}")


async def test_df_announcements_reach_subscribers(link_pair: tuple[ZenohLink, ZenohLink]) -> None:
    host, other = link_pair
    presence = other.watch_presence()
    announcements = other.subscribe(other.keys.all("df"))
    agent = await host.host("seller", lambda: b"{}")
    await wait_for(presence, Presence("seller", joined=True))
    agent.set_registrations(b"[1]")
    sample = await announcements.get()
    assert (sample.key, sample.payload) == ("agentrt/t/df/seller", b"[1]")


async def test_a_closed_link_refuses_work_and_closing_twice_is_harmless(
    link_pair: tuple[ZenohLink, ZenohLink],
) -> None:
    link, _ = link_pair
    await link.host("a", lambda: b"{}")
    link.close()
    link.close()
    assert link.state is LinkState.CLOSED
    with pytest.raises(LinkClosedError):
        link.put(link.keys.inbox("a"), b"x")
