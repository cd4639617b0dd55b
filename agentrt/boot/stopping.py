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

__all__ = ["stop_requested"]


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
                event.set()

        with contextlib.suppress(OSError):
            os.set_blocking(fd, False)
            loop.add_reader(fd, on_readable)
    return event
