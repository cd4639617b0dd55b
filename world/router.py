"""A zenoh router process with a run's access-control config (radio mode).

There is no ``zenohd`` on PyPI, so the router is a Python process with a
``mode: "router"`` session. Run it as::

    python -m world.router CONFIG.json5

It prints ``ready <endpoint>`` on stdout once it listens (the parent's ready
handshake) and runs until its stdin reaches EOF (its parent is gone, even after
SIGKILL) or it receives SIGTERM/SIGINT; it closes its session on every exit path.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from collections.abc import Sequence
from pathlib import Path
from types import FrameType

import zenoh

__all__ = ["main"]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the router until stdin closes or a termination signal; return 0."""
    parser = argparse.ArgumentParser(prog="python -m world.router", description=__doc__)
    parser.add_argument("config", type=Path, help="router JSON5 config (see world.access)")
    args = parser.parse_args(argv)
    config = zenoh.Config.from_file(str(args.config))
    endpoints = json.loads(config.get_json("listen/endpoints"))
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    session = zenoh.open(config)
    try:
        sys.stdout.write(f"ready {' '.join(endpoints)}\n")
        sys.stdout.flush()
        watcher = threading.Thread(target=_wait_eof, args=(stop,), daemon=True)
        watcher.start()
        stop.wait()
    finally:
        session.close()  # type: ignore[no-untyped-call]
    return 0


def _wait_eof(stop: threading.Event) -> None:
    sys.stdin.read()
    stop.set()


if __name__ == "__main__":
    raise SystemExit(main())
