"""The pre-imported launcher: forked agent processes work, and it never opens zenoh.

Real processes on loopback: the launcher is started with ``subprocess`` (by
:meth:`Launcher.start`), its children open their own zenoh sessions to the
test's endpoint, and every process ends before each test returns.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import signal
import sys
from collections.abc import AsyncIterator
from pathlib import Path

import pytest

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.boot.launcher import LaunchedProcess, Launcher

from .conftest import PLATFORM, Hub, Processes

pytestmark = pytest.mark.integration

ENV_AGENT = '''
import os

from agentrt import Agent, CyclicBehaviour, Performative


class Tell(CyclicBehaviour):
    async def run(self) -> None:
        msg = await self.receive()
        if msg is not None:
            value = os.environ.get(str(msg.content), "<unset>")
            await self.send(msg.create_reply(Performative.INFORM, value))


class EnvAgent(Agent):
    """Answers a request naming an environment variable with its value."""

    async def setup(self) -> None:
        self.add_behaviour(Tell())
'''


def agent_argv(processes: Processes, name: str, class_path: str) -> list[str]:
    agents = json.dumps([{"name": name, "class": class_path, "args": {"greeting": "hi "}}])
    return [
        sys.executable,
        "-m",
        "agentrt.boot.process",
        "--exit-with-parent",
        "--path",
        str(processes.folder),
        *processes.zenoh_args(),
        "--agents",
        agents,
    ]


def parent(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[1])


def threads(pid: int) -> int:
    return len(os.listdir(f"/proc/{pid}/task"))


def sockets(pid: int) -> list[str]:
    """The socket file descriptors of ``pid`` (a zenoh session holds some)."""
    found = []
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        with contextlib.suppress(OSError):
            if os.readlink(fd).startswith("socket:"):
                found.append(fd.name)
    return found


async def ended(pid: int) -> None:
    """Return when ``pid`` (not necessarily our child) has exited: a pidfd turns readable."""
    try:
        pidfd = os.pidfd_open(pid)
    except ProcessLookupError:
        return
    loop = asyncio.get_running_loop()
    done = asyncio.Event()
    loop.add_reader(pidfd, done.set)
    try:
        await done.wait()
    finally:
        loop.remove_reader(pidfd)
        os.close(pidfd)


@contextlib.asynccontextmanager
async def launcher_for(env: dict[str, str] | None = None) -> AsyncIterator[Launcher]:
    launcher = await Launcher.start(env=env)
    try:
        yield launcher
    finally:
        await launcher.aclose()


async def ask(tester: Hub, name: str, content: str) -> ACLMessage:
    await tester.transport.send(
        ACLMessage(
            Performative.REQUEST,
            sender=tester.aid,
            receivers=(AID(name, PLATFORM),),
            content=content,
        )
    )
    return await tester.inbox.get()


async def stop(child: LaunchedProcess) -> int:
    child.send_signal(signal.SIGTERM)
    return await child.wait()


async def test_a_forked_agent_process_talks_over_its_own_session_and_the_launcher_opens_none(
    processes: Processes, tester: Hub
) -> None:
    (processes.folder / "envagent.py").write_text(ENV_AGENT)
    async with launcher_for() as launcher:
        echo = await launcher.launch(agent_argv(processes, "echo", "itagents:EchoAgent"), env=None)
        told = await launcher.launch(
            agent_argv(processes, "told", "envagent:EnvAgent"),
            env={**os.environ, "FASTBOOT_SECRET": "s3cret"},
        )
        await tester.wait_live("echo", "told")
        reply = await ask(tester, "echo", "there")
        assert (reply.performative, reply.content) == (Performative.INFORM, "hi there")
        assert (await ask(tester, "told", "FASTBOOT_SECRET")).content == "s3cret"
        # Children are the launcher's, each in a session of its own.
        for child in (echo, told):
            assert parent(child.pid) == launcher.pid
            assert os.getsid(child.pid) == child.pid
            assert sockets(child.pid)
        # The launcher is single-threaded with no socket: it never opened a session.
        assert threads(launcher.pid) == 1
        assert sockets(launcher.pid) == []
        assert await stop(echo) == 0
        assert await stop(told) == 0
        await tester.wait_gone("echo")
    assert launcher._process.returncode == 0


async def test_exit_codes_and_a_restart_come_through_the_launcher(
    processes: Processes, tester: Hub
) -> None:
    async with launcher_for() as launcher:
        broken = await launcher.launch(agent_argv(processes, "x", "itagents:NoSuchAgent"), None)
        assert await broken.wait() == 1
        with pytest.raises(ProcessLookupError):
            broken.send_signal(signal.SIGTERM)
        first = await launcher.launch(agent_argv(processes, "echo", "itagents:EchoAgent"), None)
        await tester.wait_live("echo")
        first.kill()
        assert await first.wait() == -signal.SIGKILL
        await tester.wait_gone("echo")
        second = await launcher.launch(agent_argv(processes, "echo", "itagents:EchoAgent"), None)
        await tester.wait_live("echo")
        assert (await ask(tester, "echo", "again")).content == "hi again"
        assert await stop(second) == 0


async def test_children_stop_by_themselves_when_the_launcher_is_killed(
    processes: Processes, tester: Hub
) -> None:
    launcher = await Launcher.start()
    try:
        child = await launcher.launch(agent_argv(processes, "echo", "itagents:EchoAgent"), None)
        await tester.wait_live("echo")
        os.kill(launcher.pid, signal.SIGKILL)
        await ended(child.pid)  # stdin EOF: the child closed its session and left
        await tester.wait_gone("echo")
        assert await child.wait() == -signal.SIGKILL  # its end was never reported
    finally:
        await launcher.aclose()
