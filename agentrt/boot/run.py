# mypy: disallow-untyped-calls=False
"""``agentrt boot``: one platform from a boot file, each agent group in its own process.

The boot process opens the platform's listening endpoint (``[platform] listen``),
then starts the world process if the file has a ``[world]`` table and waits for
its AMS entry ``world``, then starts one process per agent group (agents with
radio routing when a world runs), waits until every agent is live in the AMS and
says so, and supervises them (:mod:`agentrt.boot.supervisor`) until SIGINT,
SIGTERM, ``--duration``, or the world's exit.

Children connect to the boot's endpoint and listen on the same host with a port
of their own, so peers find each other through the boot (gossip) and then talk
directly; nothing routes through the boot.
"""

from __future__ import annotations

import json
import socket
import sys
from pathlib import Path

from agentrt.boot.config import (
    AgentSpec,
    BootConfig,
    BootConfigError,
    RestartPolicy,
    load_boot_config,
)
from agentrt.boot.stopping import stop_requested
from agentrt.boot.supervisor import ProcessSpec, Supervisor
from agentrt.boot.tools import Write
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_link import ZenohLink

__all__ = ["boot", "process_specs"]

_ANY_HOSTS = ("0.0.0.0", "[::]")


async def boot(path: Path, *, duration: float | None, write: Write) -> int:
    """Run the boot file at ``path``; return the exit code of ``agentrt boot``.

    Exit codes: 0 after SIGINT/SIGTERM/``--duration`` or when every agent ended
    well; the world's exit code when a world runs and exits; 1 when an agent
    process failed for good; 2 for an invalid boot file.
    """
    try:
        config = load_boot_config(path)
    except BootConfigError as error:
        write(f"agentrt boot: {error}")
        return 2
    stop = stop_requested()
    listen = config.platform.listen or (f"tcp/127.0.0.1:{_free_port()}",)
    settings = ZenohSettings(
        mode=config.platform.mode,
        listen=listen,
        connect=config.platform.connect,
        multicast_scouting=config.platform.multicast_scouting,
    )
    link = await ZenohLink.open(settings, config.platform.name)
    try:
        specs, world = process_specs(config, listen)
        supervisor = Supervisor(link, say=write)
        return await supervisor.run(specs, stop, duration=duration, world=world)
    finally:
        link.close()


def process_specs(
    config: BootConfig, listen: tuple[str, ...]
) -> tuple[list[ProcessSpec], ProcessSpec | None]:
    """The agent processes and the world process (if any) for ``config``.

    Args:
        config: the validated boot file.
        listen: the boot's own listen endpoints, which the children connect to.
    """
    connect = [_reachable(endpoint) for endpoint in listen]
    child_listen = [_same_host(endpoint) for endpoint in listen]
    zenoh_args: list[str] = ["--platform", config.platform.name]
    for endpoint in connect:
        zenoh_args += ["--connect", endpoint]
    for endpoint in child_listen:
        zenoh_args += ["--listen", endpoint]
    world: ProcessSpec | None = None
    if config.world is not None:
        world = ProcessSpec(
            key="world",
            argv=(
                sys.executable,
                "-m",
                "agentrt.cli",
                "world",
                *config.world.command_options(),
                "--platform",
                config.platform.name,
                "--connect",
                connect[0],
            ),
            agents=("world",),
        )
    specs = []
    for key, agents in config.process_groups().items():
        argv = [
            sys.executable,
            "-m",
            "agentrt.boot.process",
            "--exit-with-parent",
            "--path",
            str(config.folder),
            *zenoh_args,
        ]
        if world is not None:
            argv.append("--radio")
        argv += ["--agents", json.dumps([_agent_json(a) for a in agents])]
        restart, limit = _policy(agents)
        specs.append(ProcessSpec(key, tuple(argv), tuple(a.name for a in agents), restart, limit))
    return specs, world


def _agent_json(agent: AgentSpec) -> dict[str, object]:
    return {"name": agent.name, "class": agent.class_path, "args": agent.args}


def _policy(agents: tuple[AgentSpec, ...]) -> tuple[RestartPolicy, int]:
    """A shared process restarts on failure if any of its agents asks, up to the smallest limit."""
    asking = [a.max_restarts for a in agents if a.restart is RestartPolicy.ON_FAILURE]
    if not asking:
        return RestartPolicy.NEVER, 0
    return RestartPolicy.ON_FAILURE, min(asking)


def _reachable(endpoint: str) -> str:
    """``endpoint`` as a local child connects to it (a wildcard host becomes loopback)."""
    proto, _, address = endpoint.partition("/")
    host, _, port = address.rpartition(":")
    return f"{proto}/127.0.0.1:{port}" if host in _ANY_HOSTS else endpoint


def _same_host(endpoint: str) -> str:
    """A listen endpoint on ``endpoint``'s host with a port chosen by the OS."""
    proto, _, address = endpoint.partition("/")
    host, _, _ = address.rpartition(":")
    return f"{proto}/{host}:0"


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])
