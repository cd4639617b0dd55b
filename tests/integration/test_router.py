"""``agentrt router``: zenoh's router mode, with usrpwd authentication from a config file."""

from __future__ import annotations

import asyncio
import json
import subprocess
from pathlib import Path

import pytest
import zenoh

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.state import AgentState
from agentrt.transport import AMSEntry
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_link import ZenohLink
from agentrt.transport.zenoh_transport import ZenohTransport

from .conftest import PLATFORM, Processes, free_endpoint

pytestmark = pytest.mark.integration


def router_config(folder: Path) -> Path:
    users = folder / "users.txt"
    users.write_text("alice:alice-secret\nbob:bob-secret\n")
    config = folder / "router.json5"
    auth = {"transport": {"auth": {"usrpwd": {"dictionary_file": str(users)}}}}
    config.write_text(json.dumps(auth))  # JSON is JSON5
    return config


async def start_router(processes: Processes, endpoint: str) -> subprocess.Popen[bytes]:
    router = processes.agentrt(
        "router",
        "--listen",
        endpoint,
        "--config",
        str(router_config(processes.folder)),
        stdout=subprocess.PIPE,
    )
    assert router.stdout is not None
    line = await asyncio.to_thread(router.stdout.readline)
    assert b"listening on " + endpoint.encode() in line, line
    return router


async def test_agents_as_clients_of_an_authenticating_router(processes: Processes) -> None:
    endpoint = free_endpoint()
    await start_router(processes, endpoint)
    processes.agentrt(
        "agent",
        "--class",
        "itagents:EchoAgent",
        "--name",
        "echo",
        "--path",
        str(processes.folder),
        "--platform",
        PLATFORM,
        "--mode",
        "client",
        "--connect",
        endpoint,
        "--user",
        "alice",
        env={"AGENTRT_ZENOH_PASSWORD": "alice-secret"},
    )
    transport = ZenohTransport(
        mode="client", connect=[endpoint], user="bob", password="bob-secret", platform=PLATFORM
    )
    me = AID("bob", PLATFORM)
    inbox: asyncio.Queue[ACLMessage] = asyncio.Queue()
    try:
        await transport.ams.register(AMSEntry(me, AgentState.ACTIVE, "pytest"))
        await transport.bind(me, inbox.put_nowait)
        await transport.ams.wait_live({"echo"})
        request = ACLMessage(
            Performative.REQUEST,
            sender=me,
            receivers=(AID("echo", PLATFORM),),
            content="via the router",
        )
        assert await transport.send(request) == ()
        assert (await inbox.get()).content == "via the router"
    finally:
        await transport.aclose()


async def test_a_wrong_password_is_refused(processes: Processes) -> None:
    endpoint = free_endpoint()
    await start_router(processes, endpoint)
    wrong = ZenohSettings(
        mode="client", connect=(endpoint,), user="bob", password="guess", connect_timeout_ms=1000
    )
    with pytest.raises(zenoh.ZError, match="Unable to connect"):
        link = await ZenohLink.open(wrong, PLATFORM)
        link.close()
