"""An agent's body: the only way an agent acts on or learns about the world.

A :class:`Body` turns calls such as ``move_to((x, y))`` into commands for the world
and hands out the percepts the world sends this agent alone. It holds nothing
else: there is no call that returns world state beyond the agent's own perception.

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

__all__ = ["Body"]

_log = logging.getLogger(__name__)


@final
class Body:
    """The body of agent ``name``.

    Args:
        name: The agent's name (its body in the scenario).
        send: Puts one encoded command on the world's command key; must not block.
        sync: The world runs step-synchronously: :meth:`perceive` first tells the
            world that the agent is done with the previous percept.
    """

    def __init__(self, name: str, send: Callable[[bytes], None], *, sync: bool = False) -> None:
        self.name = name
        self._send = send
        self._sync = sync
        self._latest: Percept | None = None
        self._taken = -1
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

    async def perceive(self) -> Percept:
        """Wait for a percept newer than the one this method last returned."""
        if self._sync and self._taken >= 0:
            self._command(Ready(self._taken))
        percept = await self.wait_for(lambda p: p.step > self._taken)
        self._taken = percept.step
        return percept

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
