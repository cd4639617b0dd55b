"""The ``agentrt`` command line.

Each area of the platform owns one subcommand module that exposes
``register(subparsers)``; this module only assembles them, so adding a command
never touches another area's code.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from importlib import import_module
from importlib.metadata import version

__all__ = ["main"]

# Subcommand modules, in the order they appear in ``agentrt --help``.
_COMMAND_MODULES: tuple[str, ...] = ()


def build_parser() -> argparse.ArgumentParser:
    """Build the top-level parser with every area's subcommands."""
    parser = argparse.ArgumentParser(prog="agentrt", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"agentrt {version('agentrt')}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        import_module(name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``agentrt`` with ``argv`` (default: the process arguments); return the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func = getattr(args, "func", None)
    if func is None:
        parser.print_help()
        return 2
    code: int = func(args)
    return code
