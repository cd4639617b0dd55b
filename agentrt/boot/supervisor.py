"""The boot supervisor: start agent processes, wait until they are live, restart, stop.

The supervisor owns the child processes of one ``agentrt boot`` and nothing else:
it starts them with :func:`asyncio.create_subprocess_exec` or, when boot has one,
forks them from a :class:`~agentrt.boot.launcher.Launcher` that never opened
zenoh (never ``fork`` after zenoh is open: a forked child's session hangs),
learns that their agents are live from the platform's liveliness tokens (the
AMS), applies each process's restart
policy when it ends, and on stop terminates every child (SIGTERM, then SIGKILL
after a grace period), so no process outlives the boot.

Children get a pipe on stdin that nobody writes to; when it reaches EOF the
boot (or the launcher, which ends with boot) is gone, even after SIGKILL, and
they shut down by themselves.

Of :mod:`agentrt.boot`, only this module creates tasks: one per child
process (its exit watcher) and one for the AMS view, all ended by :meth:`Supervisor.run`.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import signal
import time
from collections.abc import Callable, Coroutine, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, final

from agentrt.boot.config import RestartPolicy
from agentrt.boot.launcher import LaunchedProcess, Launcher, LauncherGoneError
from agentrt.transport.zenoh_bridge import BridgeClosedError
from agentrt.transport.zenoh_link import Presence, PresenceStream, ZenohLink

__all__ = ["ProcessSpec", "Supervisor"]

_log = logging.getLogger(__name__)

STOP_GRACE_S: Final = 10.0
"""How long a child has to exit after SIGTERM before it is killed."""


@final
@dataclass(frozen=True, slots=True)
class ProcessSpec:
    """One OS process the supervisor runs.

    Attributes:
        key: the process's name (its group name, or its only agent's name).
        argv: the command line.
        agents: names of the agents it hosts; it is live when all are in the AMS.
        restart: what to do when it ends.
        max_restarts: with ``ON_FAILURE``, how many restarts before giving up.
        env: the process's environment (default: the supervisor's); it may hold
            the process's zenoh password, so it is left out of ``repr``.
    """

    key: str
    argv: tuple[str, ...]
    agents: tuple[str, ...]
    restart: RestartPolicy = RestartPolicy.NEVER
    max_restarts: int = 0
    env: Mapping[str, str] | None = field(default=None, repr=False, compare=False)


@dataclass(slots=True)
class _Child:
    spec: ProcessSpec
    process: asyncio.subprocess.Process | LaunchedProcess
    restarts: int = 0
    running: bool = True


@dataclass(frozen=True, slots=True)
class _Exited:
    key: str
    returncode: int


@final
class Supervisor:
    """Runs a set of processes on one platform until stopped (see the module docstring).

    Invariant: every process it started has ended when :meth:`run` returns.
    """

    def __init__(
        self,
        link: ZenohLink,
        *,
        env: Mapping[str, str] | None = None,
        say: Callable[[str], None] = print,
        launcher: Launcher | None = None,
    ) -> None:
        """Supervise on ``link``'s platform.

        Args:
            link: the boot's own zenoh link, used to watch the AMS.
            env: the children's environment (default: inherited).
            say: where progress lines go (one line per event).
            launcher: forks the agent processes it can run (see
                :meth:`Launcher.handles`) instead of starting a new interpreter
                for each; the caller owns it and closes it after :meth:`run`.
        """
        self._link = link
        self._launcher = launcher
        self._env = dict(env) if env is not None else None
        self._say = say
        self._children: dict[str, _Child] = {}
        self._events: asyncio.Queue[_Exited | Presence] = asyncio.Queue()
        self._live: set[str] = set()
        self._tasks: set[asyncio.Task[None]] = set()

    async def run(
        self,
        specs: Sequence[ProcessSpec],
        stop: asyncio.Event,
        *,
        duration: float | None = None,
        world: ProcessSpec | None = None,
    ) -> int:
        """Start ``world`` (if any), then ``specs``; supervise until the run ends.

        The run ends when ``stop`` is set or ``duration`` seconds passed (exit code
        0), when ``world`` exits (its exit code), or when every process ended and
        none is restarted (0 if all exited 0, else 1).

        ``duration`` counts the run time once every agent is live in the AMS (as
        JADE and ROS users expect), never the start-up: a slow start on a loaded
        machine does not eat into it, and "all N agents live" is always said
        before a ``duration`` stop.

        Returns:
            The exit code for ``agentrt boot``.
        """
        presence = self._link.watch_presence()
        self._spawn(self._pump_presence(presence))
        try:
            return await self._run(specs, stop, duration, world)
        finally:
            await self._stop_all()
            await presence.aclose()
            for task in self._tasks:
                task.cancel()
            await asyncio.gather(*self._tasks, return_exceptions=True)

    async def _run(
        self,
        specs: Sequence[ProcessSpec],
        stop: asyncio.Event,
        duration: float | None,
        world: ProcessSpec | None,
    ) -> int:
        stopped = self._spawn_waiter(stop)
        if world is not None:
            await self._start(world)
            code = await self._await_live(world.agents, stopped, world)
            if code is not None:
                return code
            self._say(f"world live on platform {self._link.keys.platform!r}")
        started = time.monotonic()
        # All at once: launcher requests are pipelined rather than one round trip each.
        # Every start finishes (so every started process is known to _stop_all)
        # before a failure propagates.
        results = await asyncio.gather(*(self._start(s) for s in specs), return_exceptions=True)
        for result in results:
            if isinstance(result, BaseException):
                raise result
        names = tuple(name for spec in specs for name in spec.agents)
        code = await self._await_live(names, stopped, world)
        if code is not None:
            return code
        live = time.monotonic()
        self._say(
            f"all {len(names)} agents live in the AMS of platform {self._link.keys.platform!r} "
            f"({live - started:.2f} s)"
        )
        deadline = None if duration is None else live + duration
        while True:
            event = await self._next_event(stopped, deadline)
            if event is None:
                if deadline is not None and not stopped.done():
                    self._say(f"stopping: --duration {duration:g} s since all agents were live")
                return 0
            code = await self._handle(event, world)
            if code is not None:
                return code

    async def _await_live(
        self,
        names: Sequence[str],
        stopped: asyncio.Future[None],
        world: ProcessSpec | None,
    ) -> int | None:
        """Wait until all ``names`` are live; an exit code if the run ended meanwhile."""
        while not set(names) <= self._live:
            event = await self._next_event(stopped, None)
            if event is None:
                return 0
            if isinstance(event, _Exited):
                code = await self._handle(event, world)
                if code is not None:
                    return code
                child = self._children[event.key]
                if not child.running:
                    self._say(f"process {event.key!r} ended before its agents were live")
                    return event.returncode or 1
        return None

    async def _next_event(
        self, stopped: asyncio.Future[None], deadline: float | None
    ) -> _Exited | Presence | None:
        """The next event, or ``None`` when the run was stopped or its duration is over."""
        getter = asyncio.ensure_future(self._events.get())
        timeout = None if deadline is None else max(0.0, deadline - time.monotonic())
        waited: list[asyncio.Future[object]] = [getter, stopped]  # type: ignore[list-item]
        done, _ = await asyncio.wait(waited, timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
        if getter in done:
            return getter.result()
        getter.cancel()
        return None

    async def _handle(self, event: _Exited | Presence, world: ProcessSpec | None) -> int | None:
        """Apply one event; an exit code if it ends the run."""
        if isinstance(event, Presence):
            return None
        child = self._children[event.key]
        child.running = False
        if world is not None and event.key == world.key:
            self._say(f"world exited with code {event.returncode}")
            return event.returncode
        self._say(f"process {event.key!r} exited with code {event.returncode}")
        spec = child.spec
        if (
            spec.restart is RestartPolicy.ON_FAILURE
            and event.returncode != 0
            and child.restarts < spec.max_restarts
        ):
            restarts = child.restarts + 1
            self._say(f"restarting {event.key!r} ({restarts} of {spec.max_restarts})")
            await self._start(spec)
            self._children[event.key].restarts = restarts
            return None
        if not any(c.running for c in self._children.values()):
            failed = any(c.process.returncode for c in self._children.values())
            return 1 if failed else 0
        return None

    async def _start(self, spec: ProcessSpec) -> None:
        env = dict(spec.env) if spec.env is not None else self._env
        process: asyncio.subprocess.Process | LaunchedProcess | None
        process = None
        if self._launcher is not None and self._launcher.handles(spec.argv):
            try:
                process = await self._launcher.launch(spec.argv, env)
            except LauncherGoneError as error:
                _log.warning("%s; starting agent processes without it from now on", error)
                self._launcher = None
        if process is None:
            process = await asyncio.create_subprocess_exec(
                *spec.argv, stdin=asyncio.subprocess.PIPE, env=env, start_new_session=True
            )
        self._children[spec.key] = _Child(spec, process)
        self._spawn(self._watch(spec.key, process))

    async def _watch(self, key: str, process: asyncio.subprocess.Process | LaunchedProcess) -> None:
        returncode = await process.wait()
        await self._events.put(_Exited(key, returncode))

    async def _pump_presence(self, presence: PresenceStream) -> None:
        with contextlib.suppress(BridgeClosedError):
            while True:
                event = await presence.get()
                if event.joined:
                    self._live.add(event.agent)
                else:
                    self._live.discard(event.agent)
                await self._events.put(event)

    def _spawn_waiter(self, stop: asyncio.Event) -> asyncio.Future[None]:
        future: asyncio.Future[None] = asyncio.get_running_loop().create_future()

        async def wait() -> None:
            await stop.wait()
            if not future.done():
                future.set_result(None)

        self._spawn(wait())
        return future

    def _spawn(self, coro: Coroutine[object, object, None]) -> None:
        task = asyncio.create_task(coro)
        self._tasks.add(task)
        task.add_done_callback(self._tasks.discard)

    async def _stop_all(self) -> None:
        """SIGTERM every running child, wait, SIGKILL the ones still there."""
        running = [c.process for c in self._children.values() if c.process.returncode is None]
        for process in running:
            with contextlib.suppress(ProcessLookupError):
                process.send_signal(signal.SIGTERM)
        if not running:
            return
        waits = [asyncio.ensure_future(p.wait()) for p in running]
        _, pending = await asyncio.wait(waits, timeout=STOP_GRACE_S)
        for process in running:
            if process.returncode is None:
                _log.warning("process %s ignored SIGTERM; killing it", process.pid)
                with contextlib.suppress(ProcessLookupError):
                    process.kill()
        await asyncio.gather(*(p.wait() for p in running))
        for process in running:
            if process.stdin is not None:
                process.stdin.close()
