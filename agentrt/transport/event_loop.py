"""Running an agentrt program on the fastest event loop installed.

Every zenoh sample reaches asyncio through a wake-up of the loop from a foreign
thread (:mod:`agentrt.transport.zenoh_bridge`), and that wake-up is most of a
cross-process round trip. uvloop makes it about twice as cheap, so :func:`run`
uses uvloop when it is installed (``pip install agentrt[fast]``) and the
standard loop otherwise; uvloop is never required. ``AGENTRT_LOOP=asyncio`` in
the environment forces the standard loop (to compare, or to rule uvloop out).
"""

from __future__ import annotations

import asyncio
import os
from collections.abc import Callable, Coroutine, Mapping
from importlib import import_module
from importlib.util import find_spec
from typing import Literal, TypeVar

__all__ = ["LOOP_ENV", "LoopKind", "loop_kind", "run"]

T = TypeVar("T")

LoopKind = Literal["uvloop", "asyncio"]
"""Which event loop :func:`run` uses."""

LOOP_ENV = "AGENTRT_LOOP"
"""The environment variable that chooses the loop: ``uvloop``, ``asyncio`` or unset."""


def loop_kind(environ: Mapping[str, str] | None = None) -> LoopKind:
    """The loop :func:`run` will use: uvloop if installed, unless ``AGENTRT_LOOP=asyncio``.

    Raises:
        ValueError: ``AGENTRT_LOOP`` holds something else than ``uvloop`` or
            ``asyncio``, or asks for uvloop where it is not installed.
    """
    env = os.environ if environ is None else environ
    wanted = env.get(LOOP_ENV, "").strip().lower()
    if wanted not in ("", "uvloop", "asyncio"):
        raise ValueError(f"{LOOP_ENV}: expected 'uvloop' or 'asyncio', got {wanted!r}")
    installed = find_spec("uvloop") is not None
    if wanted == "uvloop" and not installed:
        raise ValueError(f"{LOOP_ENV}=uvloop, but uvloop is not installed (pip install uvloop)")
    if wanted == "asyncio" or not installed:
        return "asyncio"
    return "uvloop"


def run(main: Coroutine[object, object, T], kind: LoopKind | None = None) -> T:
    """Run ``main`` to completion on a new loop of ``kind`` (default: :func:`loop_kind`).

    Like :func:`asyncio.run`: remaining tasks are cancelled and the loop is
    closed afterwards.
    """
    chosen = loop_kind() if kind is None else kind
    factory: Callable[[], asyncio.AbstractEventLoop] | None = None
    if chosen == "uvloop":  # imported by name: uvloop is optional, even for mypy
        factory = import_module("uvloop").new_event_loop
    with asyncio.Runner(loop_factory=factory) as runner:
        return runner.run(main)
