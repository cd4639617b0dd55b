"""An agent's body: the only way an agent acts on or learns about the world.

A :class:`Body` turns calls such as ``move_to((x, y))`` into commands for the world
and hands out the percepts the world sends this agent alone. It holds nothing
else: there is no call that returns world state beyond the agent's own perception.

Several behaviours of one agent read percepts each through its own
:class:`PerceptReader` (:meth:`Body.reader`), as ROS subscribers each get every
message: a reader's cursor is its own, so readers never take percepts from one
another.

The body is transport-agnostic: it is given a ``send`` function for commands and
fed percept payloads with :meth:`Body.on_percept`; :class:`world.embodied.EmbodiedAgent`
wires both to ACL messages to and from agent ``world``.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from typing import final

from world.actions import Act, Command, MoveTo, Ready, SetVelocity, Stop, encode_command
from world.perspective import Percept, decode_percept

__all__ = ["Body", "PerceptReader"]

_log = logging.getLogger(__name__)


@final
class Body:
    """The body of agent ``name``.

    Percepts are "latest wins": the body keeps only the newest, and one older
    than it is dropped. Each :class:`PerceptReader` gets every percept newer than
    the one it last got, so a reader that keeps up sees them all, and a slow one
    skips to the newest, never back.

    Args:
        name: The agent's name (its body in the scenario).
        send: Puts one encoded command on the world's command key; must not block.
        sync: The world runs step-synchronously: it waits at each step for the
            agent's ``Ready``. The agent is done with step N once every open reader
            is done with it, that is has asked for a percept newer than N (or was
            closed); the body then sends ``Ready(N)``, once, and never for a step
            older than one it already said. An open reader that is not reading
            holds the world back (up to its think time each step), so close a
            reader you stop using, and open readers before the first percept (in
            ``setup``) if none may miss a step. With no reader open the body says
            nothing.
    """

    def __init__(self, name: str, send: Callable[[bytes], None], *, sync: bool = False) -> None:
        self.name = name
        self._send = send
        self._sync = sync
        self._latest: Percept | None = None
        self._readers: list[PerceptReader] = []
        self._own: PerceptReader | None = None
        self._ready = -1
        self._waiters: list[asyncio.Future[None]] = []
        self.percepts = 0
        """Percepts received so far."""
        self.events: list[str] = []
        """Every percept event received so far (action results, sensor contacts),
        oldest first; kept so that no watcher misses one between two percepts."""

    @property
    def latest(self) -> Percept | None:
        """The most recent percept, or None before the first."""
        return self._latest

    @property
    def ended(self) -> bool:
        """The world's final percept arrived: the run is over and no percept follows
        (a :meth:`wait_for` that the final percept does not satisfy waits for ever)."""
        return self._latest is not None and self._latest.final

    def move_to(self, target: tuple[float, float]) -> None:
        """Steer to ``target`` at up to maximum speed and stop there."""
        self._command(MoveTo((float(target[0]), float(target[1]))))

    def set_velocity(self, velocity: tuple[float, float]) -> None:
        """Hold ``velocity`` (clamped to the body's maximum speed)."""
        self._command(SetVelocity((float(velocity[0]), float(velocity[1]))))

    def stop(self) -> None:
        """Brake to a standstill."""
        self._command(Stop())

    def act(self, name: str, target: str) -> None:
        """Perform scenario action ``name`` on object ``target``; the result comes back
        as a percept event such as ``"act pick_up victim1 ok"``."""
        self._command(Act(name, target))

    def reader(self) -> PerceptReader:
        """Open a reader of this body's percepts with a cursor of its own.

        Give each behaviour that loops on percepts its own reader: each then gets
        every percept, whatever the others read. In sync mode the reader counts
        towards ``Ready`` from now until it is closed.
        """
        return PerceptReader(self)

    async def perceive(self) -> Percept:
        """Wait for a percept newer than the one this method last returned.

        This is :meth:`PerceptReader.next` on the body's own reader, opened by the
        first call: one cursor shared by every caller, which suits one behaviour
        reading percepts. Several callers take percepts from each other (each gets
        only the ones the others did not): give each its own :meth:`reader`.
        """
        if self._own is None:
            self._own = self.reader()
        return await self._own.next()

    async def wait_for(self, predicate: Callable[[Percept], bool]) -> Percept:
        """Wait until a percept satisfies ``predicate`` (the latest is checked first)."""
        while self._latest is None or not predicate(self._latest):
            waiter: asyncio.Future[None] = asyncio.get_running_loop().create_future()
            self._waiters.append(waiter)
            await waiter
        return self._latest

    async def wait_event(self, predicate: Callable[[str], bool]) -> str:
        """Wait until some percept event satisfies ``predicate`` (past ones count)."""
        await self.wait_for(lambda _: any(predicate(e) for e in self.events))
        return next(e for e in self.events if predicate(e))

    def on_percept(self, payload: bytes) -> None:
        """Take a percept payload from the world (on the loop); malformed ones are logged
        and dropped, and an older percept than the latest is ignored."""
        try:
            percept = decode_percept(payload)
        except ValueError as exc:
            _log.warning("body %s: bad percept dropped: %s", self.name, exc)
            return
        if percept.agent != self.name:
            _log.warning("body %s: percept for %r dropped", self.name, percept.agent)
            return
        if self._latest is not None and percept.step <= self._latest.step:
            return
        self._latest = percept
        self.percepts += 1
        self.events.extend(percept.events)
        waiters, self._waiters = self._waiters, []
        for waiter in waiters:
            if not waiter.done():
                waiter.set_result(None)

    def _command(self, command: Command) -> None:
        self._send(encode_command(command))

    def _readers_moved(self) -> None:
        """Say ``Ready`` for the newest step that every open reader is done with."""
        if not self._sync or not self._readers:
            return
        done = min(r._done for r in self._readers)
        if done > self._ready:
            self._ready = done
            self._command(Ready(done))

    def _open(self, reader: PerceptReader) -> None:
        self._readers.append(reader)

    def _close(self, reader: PerceptReader) -> None:
        self._readers.remove(reader)
        self._readers_moved()


@final
class PerceptReader:
    """One reader's cursor on a :class:`Body`'s percepts, open until :meth:`close`.

    Args:
        body: The body to read; :meth:`Body.reader` is the usual way to open one.

    Invariants: :meth:`next` returns percepts of strictly increasing step, each the
    newest the body had when it returned (a slow reader skips, never goes back);
    a reader moves only its own cursor, so readers do not affect each other's
    percepts (in sync mode they share the one ``Ready``, see :class:`Body`).
    """

    def __init__(self, body: Body) -> None:
        self._body = body
        self._step = -1
        self._done = -1
        self._closed = False
        body._open(self)

    @property
    def step(self) -> int:
        """The step of the percept this reader last got, or -1 before its first."""
        return self._step

    async def next(self) -> Percept:
        """Wait for a percept newer than the one this reader last got and return it.

        Calling it says this reader is done with the percept it last got (in sync
        mode that may send ``Ready``); a cancelled call leaves the cursor where it was.

        Raises:
            RuntimeError: The reader was closed.
        """
        if self._closed:
            raise RuntimeError("PerceptReader.next() on a closed reader")
        if self._done < self._step:
            self._done = self._step
            self._body._readers_moved()
        percept = await self._body.wait_for(lambda p: p.step > self._step)
        self._step = percept.step
        return percept

    def close(self) -> None:
        """Stop reading (idempotent): the world no longer waits for this reader."""
        if not self._closed:
            self._closed = True
            self._body._close(self)
