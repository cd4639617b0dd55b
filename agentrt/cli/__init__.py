"""The ``agentrt`` command line.

Each area of the platform owns one subcommand module that exposes
``register(commands: Commands)``; this module only assembles them, so adding a
command never touches another area's code. A module adds top-level commands with
``commands.add(name, ...)`` and nested ones (``agentrt taems schedule``) with
``commands.add(name, ..., group="taems")``.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from importlib import import_module
from importlib.metadata import version
from typing import Protocol

__all__ = ["Commands", "Handler", "main"]

Handler = Callable[[argparse.Namespace], int]
"""A command's entry point: parsed arguments in, exit code out."""

# Subcommand modules, in the order they appear in ``agentrt --help``.
_COMMAND_MODULES: tuple[str, ...] = (
    "agentrt.cli.platform_cmd",
    "agentrt.cli.taems_cmd",
    "agentrt.cli.schedule_cmd",
    "agentrt.cli.world_cmd",
)


class _CommandModule(Protocol):
    def register(self, commands: Commands) -> None: ...


class Commands:
    """The registry each command module adds its parsers to."""

    def __init__(self, subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
        self._top = subparsers
        self._groups: dict[str, argparse._SubParsersAction[argparse.ArgumentParser]] = {}

    def add(
        self, name: str, handler: Handler, *, help: str, group: str | None = None
    ) -> argparse.ArgumentParser:
        """Add command ``name`` (inside ``group`` when given) and return its parser."""
        target = self._top if group is None else self._group(group)
        parser = target.add_parser(name, help=help, description=help)
        parser.set_defaults(func=handler)
        return parser

    def _group(self, name: str) -> argparse._SubParsersAction[argparse.ArgumentParser]:
        if name not in self._groups:
            parser = self._top.add_parser(name, help=f"{name} tools")
            self._groups[name] = parser.add_subparsers(dest=f"{name}_command", metavar="COMMAND")
        return self._groups[name]


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every area's subcommands."""
    parser = argparse.ArgumentParser(prog="agentrt", description="agentrt command line")
    parser.add_argument("--version", action="version", version=f"agentrt {version('agentrt')}")
    commands = Commands(parser.add_subparsers(dest="command", metavar="COMMAND"))
    for name in _COMMAND_MODULES:
        module: _CommandModule = import_module(name)
        module.register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``agentrt`` with ``argv`` (default: the process arguments); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Handler | None = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    return func(args)
