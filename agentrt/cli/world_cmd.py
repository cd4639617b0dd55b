"""``agentrt world`` (run a world process) and ``agentrt render`` (draw a recorded run).

``agentrt world --scenario FILE.toml --platform P --connect EP`` joins platform
``P`` over zenoh, registers as agent ``world``, relays the embodied agents'
messages within comm range and exits when the scenario's goal is met (exit 0),
when ``max_time`` passes (exit 3), or when stopped by SIGINT/SIGTERM or by its
stdin pipe closing (its parent ``agentrt boot`` is gone; exit 4). A bad scenario
exits 2 with the file, key and reason. The password for ``--user`` comes from
``AGENTRT_ZENOH_PASSWORD``.

``agentrt render RUN.jsonl`` writes an animated GIF (and optionally PNG frames)
of a run recorded with ``--record`` (or ``--render``, which also records).
"""

from __future__ import annotations

import argparse
import asyncio
import logging
import os
import signal
import stat
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from agentrt.cli import Commands

if TYPE_CHECKING:  # imported lazily at run time: ``agentrt --help`` needs neither
    from world.scenario import Scenario

__all__ = ["register"]

PASSWORD_ENV = "AGENTRT_ZENOH_PASSWORD"
EXIT_GOAL, EXIT_BAD_INPUT, EXIT_TIMEOUT, EXIT_STOPPED = 0, 2, 3, 4


def register(commands: Commands) -> None:
    """Add ``world`` and ``render`` to ``agentrt``."""
    world = commands.add("world", _world, help="run the world process of a scenario")
    world.add_argument("--scenario", type=Path, required=True, metavar="FILE.toml")
    world.add_argument("--platform", default=os.environ.get("AGENTRT_PLATFORM", "demo"))
    world.add_argument("--connect", action="append", default=[], metavar="ENDPOINT")
    world.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    world.add_argument("--mode", choices=("peer", "client"), default="peer")
    world.add_argument("--user", default=None, help=f"usrpwd user; password in ${PASSWORD_ENV}")
    world.add_argument(
        "--speed", type=float, default=1.0, help="simulated s per real s; 0: as fast as possible"
    )
    world.add_argument("--seed", type=int, default=None, help="override the scenario's seed")
    world.add_argument("--sync", action="store_true", help="step-synchronous mode")
    world.add_argument("--think-time", type=float, default=0.5, metavar="SECONDS")
    world.add_argument("--record", type=Path, default=None, metavar="RUN.jsonl")
    world.add_argument("--render", type=Path, default=None, metavar="OUT.gif")

    render = commands.add("render", _render, help="draw a recorded run as a GIF (and PNGs)")
    render.add_argument("run", type=Path, metavar="RUN.jsonl")
    render.add_argument("--out", type=Path, default=None, metavar="OUT.gif")
    render.add_argument("--png-dir", type=Path, default=None, metavar="DIR")
    render.add_argument("--every", type=int, default=None, help="draw every n-th frame")
    render.add_argument("--scale", type=float, default=1.0, help="pixels per world unit")
    render.add_argument("--no-velocities", action="store_true")
    render.add_argument("--no-boxes", action="store_true")
    render.add_argument("--no-ranges", action="store_true")


def _world(args: argparse.Namespace) -> int:
    from world._exceptions import ScenarioError
    from world.scenario import load_scenario

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as error:
        print(f"agentrt world: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.speed < 0 or args.think_time <= 0:
        print("agentrt world: --speed must be >= 0 and --think-time > 0", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        return asyncio.run(_serve(args, scenario, args.scenario.read_text(encoding="utf-8")))
    except Exception as error:  # a tool reports, it does not dump a traceback
        print(f"agentrt world: {type(error).__name__}: {error}", file=sys.stderr)
        return 1


async def _serve(args: argparse.Namespace, scenario: Scenario, text: str) -> int:
    from agentrt.clock import RealClock
    from agentrt.transport.zenoh_config import ZenohSettings
    from world.server import RunOptions, WorldRunner
    from world.zenoh_world import serve_world

    record = args.record
    if record is None and args.render is not None:
        record = args.render.with_suffix(".jsonl")
    options = RunOptions(
        speed=args.speed,
        seed=args.seed,
        sync=args.sync,
        think_time=args.think_time,
        record=record,
        render=args.render,
        step_in_thread=True,
    )
    listen = tuple(args.listen) or (("tcp/127.0.0.1:0",) if args.mode == "peer" else ())
    settings = ZenohSettings(
        mode=args.mode,
        listen=listen,
        connect=tuple(args.connect),
        user=args.user,
        password=os.environ.get(PASSWORD_ENV, "") if args.user else None,
    )
    loop = asyncio.get_running_loop()

    def on_start(runner: WorldRunner) -> None:
        for signum in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(signum, runner.stop)
        _stop_at_stdin_eof(loop, runner.stop)
        print(f"world: live on platform {args.platform!r}", flush=True)

    summary = await serve_world(
        scenario,
        text,
        settings=settings,
        platform=args.platform,
        clock=RealClock(),
        options=options,
        on_start=on_start,
    )
    for line in summary.lines():
        print(line, flush=True)
    if record is not None:
        print(f"world: recorded the run to {record}", flush=True)
    if args.render is not None:
        print(f"world: wrote {args.render}", flush=True)
    if summary.goal_met:
        return EXIT_GOAL
    return EXIT_STOPPED if summary.stopped else EXIT_TIMEOUT


def _stop_at_stdin_eof(loop: asyncio.AbstractEventLoop, stop: Callable[[], None]) -> None:
    """When stdin is a pipe (a parent holds it), its EOF means the parent is gone."""
    from agentrt.boot.stopping import on_stdin_eof

    try:
        if stat.S_ISFIFO(os.fstat(sys.stdin.fileno()).st_mode):
            on_stdin_eof(loop, stop)
    except (OSError, ValueError):
        return


def _render(args: argparse.Namespace) -> int:
    from world._exceptions import RecordingError
    from world.recorder import load_recording
    from world.render import RenderOptions, render_recording

    try:
        recording = load_recording(args.run)
    except RecordingError as error:
        print(f"agentrt render: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    every = args.every or max(1, round(1 / (15 * recording.dt)))
    out = args.out or args.run.with_suffix(".gif")
    options = RenderOptions(
        scale=args.scale,
        velocities=not args.no_velocities,
        boxes=not args.no_boxes,
        ranges=not args.no_ranges,
    )
    count = render_recording(recording, out, options=options, every=every, png_dir=args.png_dir)
    print(f"render: wrote {count} frames to {out}")
    return 0
