"""Commands of the distributed platform: boot, agent, router, ps, df, send, sniff.

Every command that joins a platform takes the same zenoh options (``--platform``,
``--connect``, ``--listen``, ``--mode``, ``--user``, ``--scouting``); the password
for ``--user`` comes from the environment variable ``AGENTRT_ZENOH_PASSWORD`` so
that it never shows in a process list. The work is done in :mod:`agentrt.boot`.
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import os
import sys
from collections.abc import Coroutine
from pathlib import Path
from typing import TYPE_CHECKING

from agentrt.acl.performative import Performative
from agentrt.cli import Commands

if TYPE_CHECKING:  # imported where used: building the parser must not load zenoh
    from agentrt.transport.zenoh_config import ZenohSettings

__all__ = ["register"]

PASSWORD_ENV = "AGENTRT_ZENOH_PASSWORD"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


def register(commands: Commands) -> None:
    """Add this module's commands to ``agentrt``."""
    boot = commands.add("boot", _boot, help="start the agents of a TOML file and supervise them")
    boot.add_argument("--agents", type=Path, required=True, metavar="FILE.toml")
    boot.add_argument("--duration", type=float, default=None, metavar="SECONDS")

    agent = commands.add("agent", _agent, help="run one agent process joining a platform")
    agent.add_argument("--class", dest="class_path", required=True, metavar="MODULE:CLASS")
    agent.add_argument("--name", required=True)
    agent.add_argument("--args", default="{}", metavar="JSON", help="constructor keyword arguments")
    agent.add_argument("--radio", action="store_true", help="send through the world's relay")
    agent.add_argument("--path", type=Path, default=None, help="folder to put on sys.path")
    _zenoh_options(agent, default_connect=False)

    router = commands.add("router", _router, help="run a zenoh router for many machines")
    router.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    router.add_argument("--connect", action="append", default=[], metavar="ENDPOINT")
    router.add_argument(
        "--config",
        type=Path,
        default=None,
        metavar="FILE.json5",
        help="zenoh config file (access_control, transport/auth/usrpwd, ...)",
    )
    router.add_argument(
        "--exit-with-parent", action="store_true", help="also stop at stdin EOF (used by boot)"
    )

    ps = commands.add("ps", _ps, help="list the live agents of a platform (white pages)")
    _zenoh_options(ps)
    _format_option(ps)

    df = commands.add("df", _df, help="search the yellow pages of a platform")
    df.add_argument("--type", default=None)
    df.add_argument("--property", action="append", default=[], metavar="KEY=VALUE")
    _zenoh_options(df)
    _format_option(df)

    send = commands.add("send", _send, help="send one ACL message to agents of a platform")
    send.add_argument("--to", action="append", required=True, metavar="NAME")
    send.add_argument("--performative", type=Performative, default=Performative.REQUEST)
    send.add_argument("--content", default="")
    send.add_argument("--wait-reply", type=float, default=None, metavar="SECONDS")
    send.add_argument(
        "--wait-live",
        type=float,
        default=None,
        metavar="SECONDS",
        help="first wait this long at most for every receiver to be live",
    )
    _zenoh_options(send)
    _format_option(send)

    sniff = commands.add("sniff", _sniff, help="print every ACL message of a platform as it passes")
    sniff.add_argument("--count", type=int, default=None, help="stop after this many messages")
    _zenoh_options(sniff)
    _format_option(sniff)


def _zenoh_options(parser: argparse.ArgumentParser, *, default_connect: bool = True) -> None:
    parser.add_argument("--platform", default=os.environ.get("AGENTRT_PLATFORM", "demo"))
    parser.add_argument(
        "--connect",
        action="append",
        default=[],
        metavar="ENDPOINT",
        help=f"peer or router to join (default {DEFAULT_ENDPOINT})" if default_connect else None,
    )
    parser.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    parser.add_argument(
        "--mode",
        choices=("peer", "client"),
        default="client" if default_connect else "peer",
        help="zenoh mode (tools default to client: the peer they connect to routes for them)",
    )
    parser.add_argument("--user", default=None, help=f"usrpwd user; password in ${PASSWORD_ENV}")
    parser.add_argument("--scouting", action="store_true", help="enable multicast scouting")
    parser.set_defaults(default_connect=default_connect)


def _format_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--format", choices=("text", "json"), default="text")


def _settings(args: argparse.Namespace) -> ZenohSettings:
    from agentrt.transport.zenoh_config import ZenohSettings

    connect = args.connect or ([DEFAULT_ENDPOINT] if args.default_connect else [])
    password = os.environ.get(PASSWORD_ENV, "") if args.user else None
    return ZenohSettings.from_options(
        mode=args.mode,
        listen=args.listen,
        connect=connect,
        multicast_scouting=args.scouting,
        user=args.user,
        password=password,
    )


def _run(coro: Coroutine[object, object, int]) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        return asyncio.run(coro)
    except Exception as error:  # a tool reports, it does not dump a traceback
        print(f"agentrt: {type(error).__name__}: {error}", file=sys.stderr)
        return 1


def _print(line: str) -> None:
    # One write per line: unbuffered (PYTHONUNBUFFERED), print() writes the newline
    # apart, and an agent process sharing the terminal could land between the two.
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def _ps(args: argparse.Namespace) -> int:
    from agentrt.boot.tools import ps

    return _run(ps(_settings(args), args.platform, _print, args.format))


def _df(args: argparse.Namespace) -> int:
    from agentrt.boot.tools import df

    properties = {}
    for item in args.property:
        key, sep, value = item.partition("=")
        if not sep:
            print(f"agentrt df: --property {item!r}: expected KEY=VALUE", file=sys.stderr)
            return 2
        properties[key] = value
    return _run(
        df(
            _settings(args),
            args.platform,
            _print,
            args.format,
            type=args.type,
            properties=properties,
        )
    )


def _send(args: argparse.Namespace) -> int:
    from agentrt.boot.tools import send

    return _run(
        send(
            _settings(args),
            args.platform,
            _print,
            args.format,
            to=tuple(args.to),
            performative=args.performative,
            content=args.content,
            wait_reply=args.wait_reply,
            wait_live=args.wait_live,
        )
    )


def _sniff(args: argparse.Namespace) -> int:
    from agentrt.boot.tools import sniff

    def ready() -> None:
        print(f"sniffing platform {args.platform!r}", file=sys.stderr, flush=True)

    return _run(
        sniff(_settings(args), args.platform, _print, args.format, count=args.count, ready=ready)
    )


def _router(args: argparse.Namespace) -> int:
    from agentrt.boot.tools import router
    from agentrt.transport.zenoh_config import ZenohSettings

    settings = ZenohSettings(
        mode="router",
        listen=tuple(args.listen) or (DEFAULT_ENDPOINT,),
        connect=tuple(args.connect),
        config_file=args.config,
    )
    return _run(router(settings, _print, exit_with_parent=args.exit_with_parent))


def _boot(args: argparse.Namespace) -> int:
    from agentrt.boot.run import boot

    return _run(boot(args.agents, duration=args.duration, write=_print))


def _agent(args: argparse.Namespace) -> int:
    from agentrt.boot.process import exit_now, run_agent_command

    exit_now(_run(run_agent_command(args, _settings(args))))
    return 0  # not reached
