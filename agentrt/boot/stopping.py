"""How an agentrt process learns that it must stop: a signal, or its parent gone.

Every long-running agentrt process (boot, agent, router, sniff) awaits
:func:`stop_requested`, then leaves through its ``finally`` blocks, which close
its zenoh session: a process that exits with a callback subscriber still
declared never exits (zenoh-python 1.10).
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import sys
from collections.abc import Awaitable, Callable

__all__ = ["on_stdin_eof", "stop_requested", "wait_first"]


def stop_requested(*, watch_stdin: bool = False) -> asyncio.Event:
    """An event set on SIGINT or SIGTERM (and, with ``watch_stdin``, at stdin EOF).

    ``watch_stdin`` is for children of ``agentrt boot``: boot holds their stdin pipe
    open and never writes to it, so EOF means boot is gone, even after SIGKILL.
    Must be called on the running loop; the handlers stay until the loop closes.
    """
    loop = asyncio.get_running_loop()
    event = asyncio.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, event.set)
    if watch_stdin:
        with contextlib.suppress(OSError, ValueError):
            on_stdin_eof(loop, event.set)
    return event


def on_stdin_eof(loop: asyncio.AbstractEventLoop, callback: Callable[[], None]) -> None:
    """Call ``callback`` on the loop once stdin reaches EOF (its writer is gone).

    Reads and discards whatever arrives before EOF; stdin is made non-blocking.

    Raises:
        OSError, ValueError: when stdin has no usable file descriptor.
    """
    fd = sys.stdin.fileno()

    def on_readable() -> None:
        try:
            data = os.read(fd, 4096)
        except BlockingIOError:
            return
        except OSError:
            data = b""
        if not data:
            loop.remove_reader(fd)
            callback()

    os.set_blocking(fd, False)
    loop.add_reader(fd, on_readable)


async def wait_first(*waits: Awaitable[object]) -> None:
    """Return as soon as one of ``waits`` completes; the others are cancelled.

    Structured: every wait runs in a task group that this call enters and leaves,
    so none outlives it. An exception from a wait propagates (unwrapped).
    """
    first = asyncio.Event()

    async def watch(wait: Awaitable[object]) -> None:
        await wait
        first.set()

    try:
        async with asyncio.TaskGroup() as group:
            tasks = [group.create_task(watch(wait)) for wait in waits]
            await first.wait()
            for task in tasks:
                task.cancel()
    except BaseExceptionGroup as group_error:
        raise group_error.exceptions[0] from None
