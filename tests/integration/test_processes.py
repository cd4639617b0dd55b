"""Agents in separate OS processes over real zenoh on loopback (issue 3)."""

from __future__ import annotations

import asyncio
import json
import signal

import pytest

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative

from .conftest import PLATFORM, Hub, Processes, run_cli

pytestmark = pytest.mark.integration


def request(tester: Hub, to: str, content: str) -> ACLMessage:
    return ACLMessage(
        Performative.REQUEST,
        sender=tester.aid,
        receivers=(AID(to, PLATFORM),),
        content=content,
        conversation_id=f"conv-{content}",
        reply_with=f"rw-{content}",
    )


async def test_request_reply_across_processes(processes: Processes, tester: Hub) -> None:
    processes.agent("echo", "EchoAgent", '{"greeting": "hi "}')
    await tester.wait_live("echo")
    assert await tester.transport.send(request(tester, "echo", "there")) == ()
    reply = await tester.inbox.get()
    assert reply.performative is Performative.INFORM
    assert (reply.content, reply.in_reply_to, reply.conversation_id) == (
        "hi there",
        "rw-there",
        "conv-there",
    )
    assert reply.sender == AID("echo", PLATFORM)


async def test_a_contract_between_three_processes(processes: Processes, tester: Hub) -> None:
    processes.agent("cheap", "BidderAgent", '{"price": 3}')
    processes.agent("dear", "BidderAgent", '{"price": 9}')
    processes.agent("boss", "InitiatorAgent", f'{{"expect": 2, "report_to": "tester@{PLATFORM}"}}')
    report = await tester.inbox.get()
    assert report.sender == AID("boss", PLATFORM)
    assert report.content == "winner=cheap done by cheap"


async def test_ams_and_df_views_agree_across_processes(processes: Processes, tester: Hub) -> None:
    processes.agent("e1", "EchoAgent", '{"service": "one"}')
    processes.agent("e2", "EchoAgent", '{"service": "two"}')
    await tester.wait_live("e1", "e2")
    mine = {e.aid.name: e for e in await tester.transport.ams.search()}
    assert set(mine) == {"e1", "e2", "tester"}
    assert mine["e1"].container != mine["e2"].container

    ps = await run_cli(processes.folder, ["ps", "--format", "json", *processes.zenoh_args()])
    assert ps.returncode == 0, ps.stderr
    theirs = [json.loads(line) for line in ps.stdout.splitlines()]
    assert {row["aid"].split("@")[0] for row in theirs} >= {"e1", "e2", "tester"}
    for row in theirs:
        name = row["aid"].split("@")[0]
        if name in mine:
            assert row["container"] == mine[name].container

    # The DF registration happens in setup, right after the AMS entry: wait for both.
    entries = await tester.transport.df.search("echo")
    if len(entries) < 2:
        async with await tester.transport.df.subscribe("echo") as new:
            async for _ in new:
                if len(entries := await tester.transport.df.search("echo")) == 2:
                    break
    assert [(e.aid.name, e.service.name) for e in entries] == [("e1", "one"), ("e2", "two")]
    df = await run_cli(
        processes.folder,
        [
            "df",
            "--type",
            "echo",
            "--format",
            "json",
            "--property",
            "owner=e2",
            *processes.zenoh_args(),
        ],
    )
    assert df.returncode == 0, df.stderr
    assert [json.loads(line)["aid"] for line in df.stdout.splitlines()] == [f"e2@{PLATFORM}"]


async def test_a_killed_agent_vanishes_from_ams_and_df(processes: Processes, tester: Hub) -> None:
    victim = processes.agent("victim", "EchoAgent", '{"service": "v"}')
    async with await tester.transport.df.subscribe("echo") as new:
        await new.receive()  # its registration arrived
    assert [e.aid.name for e in await tester.transport.df.search("echo")] == ["victim"]
    victim.send_signal(signal.SIGKILL)
    await tester.wait_gone("victim")
    assert "victim" not in {e.aid.name for e in await tester.transport.ams.search()}
    assert await tester.transport.df.search("echo") == []
    missing = await tester.transport.send(request(tester, "victim", "anyone"))
    assert missing == (AID("victim", PLATFORM),)


async def test_garbage_on_an_inbox_is_logged_and_good_messages_get_through(
    processes: Processes, tester: Hub
) -> None:
    echo = processes.agent("echo", "EchoAgent")
    await tester.wait_live("echo")
    link = await tester.transport._get_link(None)
    key = link.keys.inbox("echo")
    await tester.transport.send(request(tester, "echo", "one"))
    for garbage in (b"\x89PNG\r\n\x1a\n", b'{"v": 1, "performative": "inf', b'{"v": 7}'):
        link.put(key, garbage)
    await tester.transport.send(request(tester, "echo", "two"))
    replies = [await tester.inbox.get(), await tester.inbox.get()]
    assert [r.content for r in replies] == ["one", "two"]
    echo.send_signal(signal.SIGTERM)
    _, stderr = await asyncio.to_thread(echo.communicate)
    assert echo.returncode == 0
    assert stderr.decode().count("dropping an undecodable message on agentrt/it/inbox/echo") == 3
