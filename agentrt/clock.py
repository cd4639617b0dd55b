"""Clocks: where agents and behaviours take their time from.

A :class:`~agentrt.Container` owns one clock and hands it to every agent it
hosts; no code in agentrt reads the time or sleeps any other way. Tests use a
:class:`VirtualClock`, simulations a clock that follows simulation time, and
real deployments a :class:`RealClock`. All times are float seconds on the
clock's own time line (not wall-clock time); only differences and the order of
instants mean anything.
"""

from __future__ import annotations

import asyncio
import heapq
import itertools
import time
from collections.abc import Sized
from typing import Protocol, final, runtime_checkable

__all__ = ["Clock", "RealClock", "VirtualClock"]


@runtime_checkable
class Clock(Protocol):
    """The time source agents and behaviours use.

    Invariants every implementation keeps: ``now()`` never decreases;
    ``sleep_until(t)`` returns only once ``now() >= t`` (at once, after one
    scheduling point, when ``t`` is already past); sleeps are cancellable and a
    cancelled sleep leaves nothing behind. Methods are called on the event
    loop's thread only.
    """

    def now(self) -> float:
        """The current time in seconds."""
        ...

    async def sleep_until(self, deadline: float) -> None:
        """Sleep until ``now() >= deadline``."""
        ...

    async def sleep(self, delay: float) -> None:
        """Sleep for ``delay`` seconds (``sleep_until(now() + delay)``)."""
        ...


@final
class RealClock:
    """Monotonic real time (``time.monotonic``, the clock asyncio's loop uses)."""

    def now(self) -> float:
        """The monotonic time in seconds."""
        return time.monotonic()

    async def sleep_until(self, deadline: float) -> None:
        """Sleep until the monotonic time reaches ``deadline``."""
        await asyncio.sleep(max(0.0, deadline - time.monotonic()))

    async def sleep(self, delay: float) -> None:
        """Sleep ``delay`` seconds (non-positive: just yield once)."""
        await asyncio.sleep(max(0.0, delay))


@final
class VirtualClock:
    """A clock that moves only when told to, or when every task is waiting on it.

    Time starts at ``start`` and moves in two ways:

    * ``await clock.advance(dt)`` moves it forward by ``dt``, firing each timer
      that falls due in deadline order and letting the woken tasks run until
      they block again before firing the next one;
    * with ``autojump=True`` (like trio's ``MockClock(autojump_threshold=0)``),
      whenever every task on the loop is blocked and a timer is pending, time
      jumps straight to the earliest deadline. A test then runs at CPU speed
      with exact virtual times, and never waits by sleeping.

    "Every task is blocked" means the loop has no ready callbacks. That is
    exact for code that only waits on futures, events, queues and this clock;
    do not mix a virtual clock with real I/O or real-time sleeps, and use one
    virtual clock per event loop. The clock binds to the running loop on first
    use. It needs asyncio's own event loop (it reads the loop's ready queue).

    >>> clock = VirtualClock(start=5.0)
    >>> clock.now()
    5.0
    """

    def __init__(self, start: float = 0.0, *, autojump: bool = False) -> None:
        self._now = float(start)
        self._autojump = autojump
        self._timers: list[tuple[float, int, asyncio.Future[None]]] = []
        self._seq = itertools.count()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ready: Sized = ()
        self._check_armed = False
        self._idle_waiters: list[asyncio.Future[None]] = []

    def now(self) -> float:
        """The current virtual time in seconds."""
        return self._now

    @property
    def autojump(self) -> bool:
        """Whether time jumps to the next timer when every task is blocked."""
        return self._autojump

    @autojump.setter
    def autojump(self, value: bool) -> None:
        self._autojump = value
        if value and self._timers:
            self._arm()

    async def sleep_until(self, deadline: float) -> None:
        """Block until virtual time reaches ``deadline``."""
        loop = self._bind()
        if deadline <= self._now:
            await asyncio.sleep(0)
            return
        future: asyncio.Future[None] = loop.create_future()
        heapq.heappush(self._timers, (deadline, next(self._seq), future))
        if self._autojump:
            self._arm()
        await future

    async def sleep(self, delay: float) -> None:
        """Block for ``delay`` virtual seconds."""
        await self.sleep_until(self._now + delay)

    async def advance(self, delta: float) -> None:
        """Move time forward by ``delta`` seconds, firing due timers in order.

        Before each timer fires, every task woken so far runs until it blocks,
        so a ticker with period 1 advanced by 3.5 has ticked exactly three
        times when this returns, and ``now()`` is then exactly ``start + 3.5``.

        Raises:
            ValueError: when ``delta`` is negative.
        """
        if delta < 0:
            raise ValueError(f"advance: expected delta >= 0, got {delta}")
        target = self._now + delta
        while True:
            await self.wait_all_tasks_blocked()
            if not self._fire_next(until=target):
                break
        self._now = max(self._now, target)

    async def wait_all_tasks_blocked(self) -> None:
        """Return once every other task on the loop is blocked."""
        loop = self._bind()
        future: asyncio.Future[None] = loop.create_future()
        self._idle_waiters.append(future)
        self._arm()
        await future

    @property
    def pending_timers(self) -> int:
        """How many sleeps are waiting on this clock (cancelled ones excluded)."""
        return sum(1 for _, _, f in self._timers if not f.done())

    def _bind(self) -> asyncio.AbstractEventLoop:
        loop = asyncio.get_running_loop()
        if self._loop is None:
            ready = getattr(loop, "_ready", None)
            if not isinstance(ready, Sized):
                raise RuntimeError("VirtualClock needs asyncio's default event loop")
            self._loop, self._ready = loop, ready
        elif self._loop is not loop:
            raise RuntimeError("VirtualClock used from a second event loop")
        return loop

    def _arm(self) -> None:
        if not self._check_armed and self._loop is not None:
            self._check_armed = True
            self._loop.call_soon(self._on_check)

    def _on_check(self) -> None:
        # Runs as a loop callback; anything else runnable is in the ready queue.
        assert self._loop is not None
        if len(self._ready):
            self._loop.call_soon(self._on_check)
            return
        self._check_armed = False
        if self._idle_waiters:
            waiters, self._idle_waiters = self._idle_waiters, []
            for waiter in waiters:
                if not waiter.done():
                    waiter.set_result(None)
        elif self._autojump:
            self._fire_next(until=None)
        if self._autojump and self._timers:
            self._arm()

    def _fire_next(self, until: float | None) -> bool:
        """Fire every timer at the earliest live deadline (<= ``until``)."""
        timers = self._timers
        while timers and timers[0][2].done():
            heapq.heappop(timers)
        if not timers or (until is not None and timers[0][0] > until):
            return False
        deadline = timers[0][0]
        self._now = max(self._now, deadline)
        while timers and timers[0][0] == deadline:
            _, _, future = heapq.heappop(timers)
            if not future.done():
                future.set_result(None)
        return True
