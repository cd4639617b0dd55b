"""Booted runs with a world: a router that enforces the radio gate, and its clients.

A ``[world]`` run only keeps the world's comm-range gate if no agent process can
reach another agent's keys except through the world. So :func:`radio_run` makes
every process of the run a zenoh *client* of one router started for the run
(``agentrt router``), with a fresh usrpwd password per process and the router's
access-control rules from :func:`world.access.generate_access`: each agent may
put only on its own outbox and subscribe only to its own inbox (plus the
directories); the world and boot's supervisor (user ``admin``) may do anything.

The credentials and the router config live in a private run folder that is
deleted when the run ends; each child gets its password in
``AGENTRT_ZENOH_PASSWORD`` (never on its command line).

Invariants: the router is listening before any client opens a session, and it
is stopped only after the supervisor has ended every other process of the run.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import signal
import sys
import tempfile
from collections.abc import AsyncIterator, Sequence
from pathlib import Path
from typing import Final

from agentrt.boot.config import BootConfig
from agentrt.boot.specs import agents_json, reachable, restart_policy
from agentrt.boot.supervisor import STOP_GRACE_S, ProcessSpec
from agentrt.transport.zenoh_config import ZenohSettings
from world.access import WORLD_USER, RadioAccess, generate_access

__all__ = [
    "ADMIN_USER",
    "RadioPlan",
    "RouterError",
    "radio_plan",
    "run_folder",
    "running_router",
]

_log = logging.getLogger(__name__)

ADMIN_USER: Final = "admin"
"""The zenoh user of boot's own supervisor session (full access to the platform)."""

CONNECT_TIMEOUT_MS: Final = 10_000
"""How long a client waits for the router; a refused login shows only as this timeout."""


class RouterError(RuntimeError):
    """The run's router could not be started (it exited before listening)."""


class RadioPlan:
    """The processes and sessions of one ``[world]`` run, built from its access files.

    Attributes:
        access: the run's credentials and router config.
        listen: the router's listen endpoints (the boot file's ``listen``).
        connect: where local clients connect (a wildcard host becomes loopback).
        world: the world process (user ``world``).
        agents: one process per agent, each its own zenoh user.
    """

    def __init__(
        self,
        access: RadioAccess,
        listen: Sequence[str],
        world: ProcessSpec,
        agents: Sequence[ProcessSpec],
    ) -> None:
        self.access = access
        self.listen = tuple(listen)
        self.connect = reachable(access.listen)
        self.world = world
        self.agents = tuple(agents)

    def admin_settings(self) -> ZenohSettings:
        """The settings of boot's own supervisor session, as user ``admin``."""
        return ZenohSettings(
            mode="client",
            connect=(self.connect,),
            user=ADMIN_USER,
            password=self.access.passwords[ADMIN_USER],
            connect_timeout_ms=CONNECT_TIMEOUT_MS,
        )

    def router_argv(self) -> tuple[str, ...]:
        """``agentrt router`` for this run, stopping by itself if boot is gone."""
        argv = [sys.executable, "-m", "agentrt.cli", "router", "--exit-with-parent"]
        for endpoint in self.listen:
            argv += ["--listen", endpoint]
        return (*argv, "--config", str(self.access.router_config))


def radio_plan(config: BootConfig, listen: Sequence[str], folder: Path) -> RadioPlan:
    """Write the run's access files into ``folder`` and plan its processes.

    Args:
        config: a validated boot file with a ``[world]`` table (every agent in its
            own process: the config refuses shared processes in world runs).
        listen: the router's endpoints; the first is the one clients connect to.
        folder: a private folder for ``credentials.txt`` and ``router.json5``.
    """
    assert config.world is not None, "radio_plan needs a [world] table"
    platform = config.platform.name
    names = [agent.name for agent in config.agents]
    access = generate_access(folder, platform, names, listen=listen[0], admins=(ADMIN_USER,))
    connect = reachable(access.listen)

    def client(user: str) -> list[str]:
        return ["--platform", platform, "--connect", connect, "--mode", "client", "--user", user]

    world = ProcessSpec(
        key=WORLD_USER,
        argv=(
            sys.executable,
            "-m",
            "agentrt.cli",
            "world",
            *config.world.command_options(),
            *client(WORLD_USER),
        ),
        agents=(WORLD_USER,),
        env=access.child_env(WORLD_USER),
    )
    agents = []
    for key, group in config.process_groups().items():
        (agent,) = group
        argv = (
            sys.executable,
            "-m",
            "agentrt.boot.process",
            "--exit-with-parent",
            "--path",
            str(config.folder),
            *client(agent.name),
            "--radio",
            "--agents",
            agents_json([agent]),
        )
        restart, limit = restart_policy(group)
        agents.append(
            ProcessSpec(key, argv, (agent.name,), restart, limit, env=access.child_env(agent.name))
        )
    return RadioPlan(access, listen, world, agents)


@contextlib.asynccontextmanager
async def running_router(plan: RadioPlan) -> AsyncIterator[None]:
    """Run the plan's router for the body of the ``async with``; stop it afterwards.

    Entered once the router says it is listening, so clients can connect at once.

    Raises:
        RouterError: the router exited before listening (e.g. its port is taken).
    """
    process = await asyncio.create_subprocess_exec(
        *plan.router_argv(),
        stdin=asyncio.subprocess.PIPE,
        stdout=asyncio.subprocess.PIPE,
        start_new_session=True,
    )
    try:
        assert process.stdout is not None
        if not await process.stdout.readline():
            code = await process.wait()
            raise RouterError(f"the run's zenoh router exited with code {code} before listening")
        yield
    finally:
        await _stop(process)


async def _stop(process: asyncio.subprocess.Process) -> None:
    if process.returncode is None:
        with contextlib.suppress(ProcessLookupError):
            process.send_signal(signal.SIGTERM)
        try:
            await asyncio.wait_for(process.wait(), STOP_GRACE_S)
        except TimeoutError:
            _log.warning("the run's router %s ignored SIGTERM; killing it", process.pid)
            with contextlib.suppress(ProcessLookupError):
                process.kill()
            await process.wait()
    if process.stdin is not None:
        process.stdin.close()


def run_folder() -> tempfile.TemporaryDirectory[str]:
    """A private folder (mode 0700) for one run's credentials, deleted at exit."""
    return tempfile.TemporaryDirectory(prefix="agentrt-run-")
