"""Real OS processes on loopback: fixtures that start them and always clean up.

Every process is started with ``subprocess`` (never fork after zenoh is open),
connects to the test's own zenoh endpoint on 127.0.0.1 with multicast scouting
off, and is terminated (then killed) at teardown whatever the test did.
"""

from __future__ import annotations

import asyncio
import os
import shutil
import signal
import socket
import subprocess
import sys
from collections.abc import AsyncIterator, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.state import AgentState
from agentrt.transport import AMSEntry, AMSEventKind
from agentrt.transport.zenoh_transport import ZenohTransport

PLATFORM = "it"
HERE = Path(__file__).parent


def free_endpoint() -> str:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{sock.getsockname()[1]}"


@dataclass
class Processes:
    """Child processes of one test; all of them end at teardown."""

    folder: Path
    endpoint: str
    started: list[subprocess.Popen[bytes]] = field(default_factory=list)

    def agentrt(
        self, *args: str, stdout: int | None = None, env: dict[str, str] | None = None
    ) -> subprocess.Popen[bytes]:
        """Start ``python -m agentrt.cli ARGS`` (stderr captured, for assertions)."""
        process = subprocess.Popen(
            [sys.executable, "-m", "agentrt.cli", *args],
            cwd=self.folder,
            stdout=stdout,
            stderr=subprocess.PIPE,
            env=None if env is None else {**os.environ, **env},
        )
        self.started.append(process)
        return process

    def zenoh_args(self) -> list[str]:
        return ["--platform", PLATFORM, "--connect", self.endpoint, "--listen", "tcp/127.0.0.1:0"]

    def agent(self, name: str, cls: str, args: str = "{}") -> subprocess.Popen[bytes]:
        """Start one agent process of :mod:`itagents`."""
        return self.agentrt(
            "agent",
            "--class",
            f"itagents:{cls}",
            "--name",
            name,
            "--args",
            args,
            "--path",
            str(self.folder),
            *self.zenoh_args(),
        )

    def cleanup(self) -> None:
        for process in self.started:
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for process in self.started:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            if process.stderr is not None:
                process.stderr.close()
            if process.stdout is not None:
                process.stdout.close()


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
def processes(tmp_path: Path, endpoint: str) -> Iterator[Processes]:
    shutil.copy(HERE / "itagents.py", tmp_path / "itagents.py")
    procs = Processes(tmp_path, endpoint)
    try:
        yield procs
    finally:
        procs.cleanup()


@dataclass
class Hub:
    """The test's own container-less presence: a transport, and an agent ``tester``."""

    transport: ZenohTransport
    inbox: asyncio.Queue[ACLMessage]
    aid: AID

    async def wait_live(self, *names: str) -> None:
        """Wait until every name is live in the AMS view (liveliness; no timed waits)."""
        await self.transport.ams.wait_live(set(names))

    async def wait_gone(self, name: str) -> None:
        """Wait until ``name`` has left the AMS."""
        events = await self.transport.ams.subscribe()
        try:
            if not any(e.aid.name == name for e in await self.transport.ams.search()):
                return
            while True:
                event = await events.receive()
                if event.kind is AMSEventKind.LEFT and event.entry.aid.name == name:
                    return
        finally:
            await events.aclose()


@pytest.fixture
async def tester(endpoint: str) -> AsyncIterator[Hub]:
    transport = ZenohTransport(listen=[endpoint], platform=PLATFORM)
    inbox: asyncio.Queue[ACLMessage] = asyncio.Queue()
    me = AID("tester", PLATFORM)
    try:
        await transport.ams.register(AMSEntry(me, AgentState.ACTIVE, "pytest"))
        await transport.bind(me, inbox.put_nowait)
        yield Hub(transport, inbox, me)
    finally:
        await transport.aclose()


async def run_cli(folder: Path, args: Sequence[str]) -> subprocess.CompletedProcess[str]:
    """Run ``agentrt ARGS`` to completion (for ps, df, send) off the loop.

    The loop must stay free meanwhile: it answers the tool's AMS and DF queries
    for the test's own agent.
    """
    return await asyncio.to_thread(
        subprocess.run,
        [sys.executable, "-m", "agentrt.cli", *args],
        cwd=folder,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
