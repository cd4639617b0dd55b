"""A clock that follows the world's simulation time (the core's Clock Protocol).

Agents of a world run on simulated time: the world publishes ``world/clock`` after
every step, and a :class:`WorldClock` fed with those samples (:meth:`advance_to`)
wakes sleepers in deadline order. A world running at 10× real time therefore
makes every agent behaviour, timeout and ticker run at 10× too, and a paused
world pauses them.

Invariants (those of :class:`agentrt.clock.Clock`): ``now()`` never decreases;
``sleep_until(t)`` returns only once ``now() >= t``; a cancelled sleep leaves
nothing behind. All methods run on the loop's thread.
"""

from __future__ import annotations

import asyncio
import heapq
import itertools
from typing import final

__all__ = ["WorldClock"]


@final
class WorldClock:
    """Simulated seconds as last published by the world; starts at ``start``."""

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)
        self._timers: list[tuple[float, int, asyncio.Future[None]]] = []
        self._seq = itertools.count()

    def now(self) -> float:
        """The latest simulation time received."""
        return self._now

    def advance_to(self, time: float) -> None:
        """Move to ``time`` (ignored if earlier) and wake every sleeper now due."""
        if time <= self._now:
            return
        self._now = time
        timers = self._timers
        while timers and timers[0][0] <= time:
            _, _, future = heapq.heappop(timers)
            if not future.done():
                future.set_result(None)

    async def sleep_until(self, deadline: float) -> None:
        """Block until the world's time reaches ``deadline``."""
        if deadline <= self._now:
            await asyncio.sleep(0)
            return
        future: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        heapq.heappush(self._timers, (deadline, next(self._seq), future))
        # A cancelled sleep cancels its future; advance_to skips done futures.
        await future

    async def sleep(self, delay: float) -> None:
        """Block for ``delay`` simulated seconds."""
        await self.sleep_until(self._now + delay)

    @property
    def pending_timers(self) -> int:
        """Sleepers waiting on this clock."""
        return sum(1 for _, _, f in self._timers if not f.done())
