"""The AMS view's event order, driven sample by sample (no network timing involved).

zenoh may deliver an agent's announcement before its liveliness token; the view
must still say JOINED only once the agent is live, because subscribers send to
an agent the moment they see it join.
"""

from __future__ import annotations

from collections.abc import AsyncIterator

import pytest

from agentrt.acl.aid import AID
from agentrt.state import AgentState
from agentrt.transport.directory import AMSEntry, AMSEventKind
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_directory import ZenohWhitePages, encode_entry
from agentrt.transport.zenoh_link import Presence, RawSample, ZenohLink


@pytest.fixture
async def link(endpoint: str) -> AsyncIterator[ZenohLink]:
    opened = await ZenohLink.open(ZenohSettings(listen=(endpoint,)), "t")
    try:
        yield opened
    finally:
        opened.close()


def white_pages_on(link: ZenohLink) -> ZenohWhitePages:
    """A view whose link is ``link``, fed only by the test (never started)."""

    async def get_link(platform: str | None) -> ZenohLink:
        return link

    return ZenohWhitePages(get_link)


def _announce(link: ZenohLink, name: str, state: AgentState = AgentState.ACTIVE) -> RawSample:
    entry = AMSEntry(AID(name, "t"), state, "c1")
    return RawSample(link.keys.ams(name), encode_entry(entry))


async def test_joined_waits_for_the_token_when_the_announcement_comes_first(
    link: ZenohLink,
) -> None:
    view = white_pages_on(link)
    events = await view.subscribe()
    view._on_announce(_announce(link, "early"))
    assert events.receive_nowait() is None
    assert not view.is_live("early")

    view._on_presence(Presence("early", joined=True))
    event = events.receive_nowait()
    assert event is not None and (event.kind, event.entry.aid.name) == (
        AMSEventKind.JOINED,
        "early",
    )
    assert view.is_live("early")

    view._on_announce(_announce(link, "early", AgentState.SUSPENDED))
    event = events.receive_nowait()
    assert event is not None and event.kind is AMSEventKind.STATE_CHANGED
    await events.aclose()


async def test_an_agent_that_leaves_before_its_token_arrives_never_joins(
    link: ZenohLink,
) -> None:
    view = white_pages_on(link)
    events = await view.subscribe()
    view._on_announce(_announce(link, "brief"))
    view._on_presence(Presence("brief", joined=False))
    view._on_presence(Presence("other", joined=True))
    kinds = []
    while (event := events.receive_nowait()) is not None:
        kinds.append((event.kind, event.entry.aid.name))
    assert (AMSEventKind.JOINED, "brief") not in kinds
    await events.aclose()
