"""The one bridge from zenoh's callback threads to the asyncio loop.

Zenoh runs every subscriber, queryable and reply callback on its own threads. The
only thing such a callback does in agentrt is :meth:`LoopBridge.push`: it hands
the item to the loop that owns the bridge, and the loop's consumers ``await
get()``. Nothing else in agentrt touches zenoh objects from a foreign thread.

Back-pressure: the bridge holds at most ``capacity`` items that the loop has not
consumed. When it is full, ``push`` blocks the zenoh callback thread (so zenoh's
own channel fills and, with ``CongestionControl.BLOCK``, the sender slows down)
instead of growing memory or dropping ACL messages. ``close()`` wakes any blocked
callback, which then drops its item: a closed bridge never blocks zenoh, so
undeclaring a subscriber (which waits for running callbacks) cannot deadlock.

Two ways to consume: ``await get()`` (a reader task), or a loop-side ``handler``
given at construction, which the loop calls synchronously for each item as it
arrives (used to answer queries and to keep views current without a task).

Cost: one ``call_soon_threadsafe`` wakes the loop per burst, not per item; items
that arrive while a wake-up is pending ride along with it.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar, final

__all__ = ["BridgeClosedError", "BridgeStatistics", "LoopBridge"]

T = TypeVar("T")

_log = logging.getLogger(__name__)


class BridgeClosedError(Exception):
    """``get()`` on a bridge that was closed and has no items left."""


@final
@dataclass(frozen=True, slots=True)
class BridgeStatistics:
    """A snapshot of a bridge's counters.

    Attributes:
        pushed: items handed over by zenoh threads and queued.
        delivered: items returned by ``get``.
        dropped_closed: items pushed after ``close()`` and discarded.
        blocked: pushes that had to wait for the loop to make room.
    """

    pushed: int
    delivered: int
    dropped_closed: int
    blocked: int


@final
class LoopBridge(Generic[T]):
    """A bounded, blocking hand-off from foreign threads into one asyncio loop.

    Invariants: at most ``capacity`` items are queued; ``push`` is the only method
    foreign threads call; ``get``/``get_nowait``/``close`` run on the loop.
    """

    def __init__(
        self,
        loop: asyncio.AbstractEventLoop,
        capacity: int,
        handler: Callable[[T], None] | None = None,
    ) -> None:
        """Create a bridge into ``loop`` holding at most ``capacity`` items.

        Args:
            loop: the loop that consumes the items.
            capacity: how many unconsumed items may wait before ``push`` blocks.
            handler: if given, called on the loop for each item as it arrives
                (then ``get`` is not used); an exception it raises is logged
                and the next item is still handled.

        Raises:
            ValueError: ``capacity`` is below 1.
        """
        if capacity < 1:
            raise ValueError(f"bridge capacity must be at least 1, got {capacity}")
        self._loop = loop
        self._loop_thread = threading.get_ident()  # bridges are made on their loop
        self._handler = handler
        self._capacity = capacity
        self._lock = threading.Lock()
        self._not_full = threading.Condition(self._lock)
        self._incoming: deque[T] = deque()  # guarded by _lock; filled by zenoh threads
        self._ready: deque[T] = deque()  # loop-only
        self._unconsumed = 0  # guarded by _lock: len(_incoming) + len(_ready)
        self._blocked_pushers = 0  # guarded by _lock
        self._wake_pending = False  # guarded by _lock
        self._closed = False
        self._waiter: asyncio.Future[None] | None = None
        self._pushed = 0
        self._delivered = 0
        self._dropped_closed = 0
        self._blocked = 0

    # -- foreign threads ---------------------------------------------------------
    def push(self, item: T) -> None:
        """Queue ``item`` for the loop; block while the bridge is full.

        Called from zenoh's threads. Never raises: after ``close()`` (or if the loop
        has closed) the item is counted as dropped.
        """
        with self._lock:
            if self._unconsumed >= self._capacity and not self._closed:
                self._blocked += 1
                self._blocked_pushers += 1
                while self._unconsumed >= self._capacity and not self._closed:
                    self._not_full.wait()
                self._blocked_pushers -= 1
            if self._closed:
                self._dropped_closed += 1
                return
            self._incoming.append(item)
            self._unconsumed += 1
            self._pushed += 1
            wake = not self._wake_pending
            self._wake_pending = True
        if wake:
            try:
                self._loop.call_soon_threadsafe(self._transfer)
            except RuntimeError:  # the loop is closed: nobody will read this bridge
                self.close()

    def callback(self) -> Callable[[T], None]:
        """The function to give zenoh as a callback (it only calls :meth:`push`)."""
        return self.push

    # -- the loop ----------------------------------------------------------------
    def _transfer(self) -> None:
        with self._lock:
            self._ready.extend(self._incoming)
            self._incoming.clear()
            self._wake_pending = False
        if self._handler is not None:
            self._run_handler(self._handler)
        self._wake()

    def set_handler(self, handler: Callable[[T], None]) -> None:
        """Switch to handler mode: call ``handler`` on the loop for each item.

        Items queued before the switch are handed to ``handler`` at once, in order.
        Must be called on the loop.
        """
        self._handler = handler
        self._transfer_now()
        self._run_handler(handler)

    def _run_handler(self, handler: Callable[[T], None]) -> None:
        ready = self._ready
        count = len(ready)
        while ready:
            item = ready.popleft()
            try:
                handler(item)
            except Exception:
                _log.exception("bridge handler failed; continuing with the next item")
        self._consumed(count)

    def _consumed(self, count: int) -> None:
        """Free ``count`` slots, waking blocked pushers."""
        if count == 0:
            return
        self._delivered += count
        with self._lock:
            self._unconsumed -= count
            if self._blocked_pushers:
                self._not_full.notify_all()

    def _wake(self) -> None:
        waiter = self._waiter
        if waiter is not None and not waiter.done():
            waiter.set_result(None)

    def get_nowait(self) -> T | None:
        """The next item, or ``None`` if none is queued right now (never blocks)."""
        if not self._ready:
            self._transfer_now()
        if not self._ready:
            return None
        item = self._ready.popleft()
        self._consumed(1)
        return item

    async def get(self) -> T:
        """The next item, waiting for one.

        Raises:
            BridgeClosedError: the bridge is closed and every queued item was taken.
        """
        while True:
            item = self.get_nowait()
            if item is not None:
                return item
            if self._closed:
                raise BridgeClosedError("bridge closed")
            self._waiter = self._loop.create_future()
            try:
                await self._waiter
            finally:
                self._waiter = None

    def _transfer_now(self) -> None:
        with self._lock:
            if self._incoming:
                self._ready.extend(self._incoming)
                self._incoming.clear()

    def close(self) -> None:
        """Stop accepting items and wake blocked pushers and the waiting getter.

        Items already queued can still be taken with ``get``; afterwards ``get``
        raises :class:`BridgeClosedError`. Idempotent; may be called from any thread
        (the waiting getter is woken on the loop).
        """
        with self._lock:
            self._closed = True
            self._not_full.notify_all()
        if threading.get_ident() == self._loop_thread:
            self._wake()
        else:
            try:
                self._loop.call_soon_threadsafe(self._wake)
            except RuntimeError:
                pass

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""
        return self._closed

    def statistics(self) -> BridgeStatistics:
        """A snapshot of the counters."""
        with self._lock:
            return BridgeStatistics(
                pushed=self._pushed,
                delivered=self._delivered,
                dropped_closed=self._dropped_closed,
                blocked=self._blocked,
            )
