"""An agent process: one container hosting a group of agents, joined to a platform.

Started by ``agentrt boot`` (one per agent group, as ``python -m
agentrt.boot.process``) or by ``agentrt agent`` on any machine. It imports each
agent's class (``module:Class``, with the boot file's folder on ``sys.path``),
starts the agents in one :class:`~agentrt.Container` over a
:class:`~agentrt.transport.ZenohTransport`, and runs until SIGINT/SIGTERM, until
its parent boot is gone (``--exit-with-parent``), or until every agent is deleted.
The transport, and with it the zenoh session, is closed on every exit path.

Exit codes: 0 on a requested stop or when every agent ended; 1 when an agent
could not be loaded or started (the reason is printed), which the boot's
``on-failure`` policy restarts.
"""

from __future__ import annotations

import argparse
import asyncio
import importlib
import json
import os
import socket
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, final

from agentrt.agent import Agent
from agentrt.boot.stopping import stop_requested, wait_first
from agentrt.container import Container
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_transport import ZenohTransport

__all__ = ["AgentLaunch", "AgentLoadError", "load_agent_class", "run_agents"]


class AgentLoadError(Exception):
    """An agent class that cannot be imported, found, or constructed as given."""


@final
@dataclass(frozen=True, slots=True)
class AgentLaunch:
    """What is needed to construct one agent: ``cls(name, **args)``."""

    name: str
    class_path: str
    args: Mapping[str, object]


def _report(line: str) -> None:
    """Say why this process stops early, on stderr (boot shows children's output)."""
    sys.stderr.write(line + "\n")
    sys.stderr.flush()


def load_agent_class(class_path: str) -> type[Agent]:
    """Import ``module:Class`` (dots allowed on both sides) and check it is an Agent.

    Raises:
        AgentLoadError: the module or attribute is missing, or it is not an Agent class.
    """
    module_name, sep, attribute = class_path.partition(":")
    if not sep or not module_name or not attribute:
        raise AgentLoadError(f"class {class_path!r}: expected MODULE:CLASS")
    try:
        found: object = importlib.import_module(module_name)
    except ImportError as error:
        raise AgentLoadError(
            f"class {class_path!r}: cannot import {module_name!r}: {error}"
        ) from None
    for part in attribute.split("."):
        try:
            found = getattr(found, part)
        except AttributeError:
            raise AgentLoadError(
                f"class {class_path!r}: {module_name!r} has no {attribute!r}"
            ) from None
    if not (isinstance(found, type) and issubclass(found, Agent)):
        raise AgentLoadError(f"class {class_path!r}: expected a subclass of agentrt.Agent")
    return found


def _construct(launch: AgentLaunch) -> Agent:
    # The boot file's args are free keyword arguments; the class checks them.
    arguments: dict[str, Any] = dict(launch.args)
    return load_agent_class(launch.class_path)(launch.name, **arguments)


async def run_agents(
    launches: Sequence[AgentLaunch],
    settings: ZenohSettings,
    platform: str,
    *,
    radio: bool = False,
    watch_stdin: bool = False,
) -> int:
    """Run ``launches`` in one container on ``platform`` until stopped; return the exit code."""
    stop = stop_requested(watch_stdin=watch_stdin)
    try:
        agents = [_construct(launch) for launch in launches]
    except AgentLoadError as error:
        _report(f"agentrt agent: {error}")
        return 1
    except Exception as error:  # the agent's own constructor failed
        _report(f"agentrt agent: constructing the agents failed: {type(error).__name__}: {error}")
        return 1
    transport = ZenohTransport(settings=settings, platform=platform, radio=radio)
    name = f"{socket.gethostname()}-{os.getpid()}"
    try:
        async with Container(platform=platform, transport=transport, name=name) as container:
            for agent in agents:
                await container.start(agent)
            await wait_first(container.wait(), stop.wait())
        return 0
    except Exception as error:
        _report(f"agentrt agent: {type(error).__name__}: {error}")
        return 1
    finally:
        await transport.aclose()


async def run_agent_command(args: argparse.Namespace, settings: ZenohSettings) -> int:
    """``agentrt agent --class ... --name ...``: one agent in this process."""
    if args.path is not None:
        sys.path.insert(0, str(args.path))
    try:
        arguments = json.loads(args.args)
    except json.JSONDecodeError as error:
        _report(f"agentrt agent: --args: expected a JSON object: {error}")
        return 2
    if not isinstance(arguments, dict):
        _report("agentrt agent: --args: expected a JSON object")
        return 2
    launch = AgentLaunch(args.name, args.class_path, arguments)
    return await run_agents([launch], settings, args.platform, radio=args.radio)


def main(argv: Sequence[str] | None = None) -> int:
    """The entry point of an agent process started by ``agentrt boot``."""
    parser = argparse.ArgumentParser(prog="python -m agentrt.boot.process")
    parser.add_argument("--agents", required=True, help="JSON list of {name, class, args}")
    parser.add_argument("--platform", required=True)
    parser.add_argument("--connect", action="append", default=[])
    parser.add_argument("--listen", action="append", default=[])
    parser.add_argument("--mode", choices=("peer", "client"), default="peer")
    parser.add_argument("--user", default=None)
    parser.add_argument("--path", type=Path, default=None)
    parser.add_argument("--radio", action="store_true")
    parser.add_argument("--exit-with-parent", action="store_true")
    args = parser.parse_args(argv)
    if args.path is not None:
        sys.path.insert(0, str(args.path))
    launches = [
        AgentLaunch(a["name"], a["class"], a.get("args", {})) for a in json.loads(args.agents)
    ]
    settings = ZenohSettings(
        mode=args.mode,
        listen=tuple(args.listen),
        connect=tuple(args.connect),
        user=args.user,
        password=os.environ.get("AGENTRT_ZENOH_PASSWORD", "") if args.user else None,
    )
    return asyncio.run(
        run_agents(
            launches, settings, args.platform, radio=args.radio, watch_stdin=args.exit_with_parent
        )
    )


def exit_now(code: int) -> None:
    """End an agent process whose zenoh session is already closed, skipping finalizers.

    zenoh-python 1.10 can panic in a network thread while the interpreter
    finalizes (seen under load: ``static_init ... AccessError``); every session is
    closed by now and the output is flushed, so nothing is lost by leaving at once.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    exit_now(main())
