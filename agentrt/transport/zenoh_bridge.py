"""The one bridge from zenoh's threads to the asyncio loop.

Zenoh delivers samples, queries and replies on its own threads. agentrt hands
every one of them to the loop that owns a :class:`LoopBridge`, whose consumers
``await get()`` or set a loop-side handler. Nothing else in agentrt touches zenoh
objects from a foreign thread. Items arrive in one of two ways:

* :meth:`LoopBridge.feed` (subscriptions, the high-rate path): zenoh puts samples
  into its own bounded FIFO channel, without the GIL; one reader thread per
  subscription waits on the channel, takes whatever has piled up (up to
  :data:`FEED_BATCH`) and hands the batch over at once. A flood then costs one
  GIL hand-off and one loop wake-up per batch, not per sample: with a Python
  callback per sample the callback thread and the loop fight over the GIL for
  every message, which measured about 6 us of CPU per message here.
* :meth:`LoopBridge.push` (callbacks: queries, replies), one item at a time.

Back-pressure: the bridge holds at most ``capacity`` items that the loop has not
consumed. When it is full, the feeding thread blocks (so zenoh's channel fills
and, with ``CongestionControl.BLOCK``, the sender slows down) instead of growing
memory or dropping ACL messages. ``close()`` wakes a blocked thread, which then
drops its items: a closed bridge never blocks zenoh, so undeclaring a subscriber
cannot deadlock.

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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Final, Generic, Protocol, TypeVar, final

__all__ = ["FEED_BATCH", "BridgeClosedError", "BridgeStatistics", "Channel", "LoopBridge"]

T = TypeVar("T")
S = TypeVar("S")
S_co = TypeVar("S_co", covariant=True)

FEED_BATCH: Final = 256
"""The most samples a feeding thread takes from its channel per hand-over."""


class Channel(Protocol[S_co]):
    """What :meth:`LoopBridge.feed` reads: a zenoh FIFO channel handler.

    ``recv`` blocks (zenoh releases the GIL meanwhile) and raises once the
    channel is closed and empty; ``try_recv`` returns ``None`` when it is empty.
    """

    def recv(self) -> S_co: ...

    def try_recv(self) -> S_co | None: ...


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
        self.push_many((item,))

    def push_many(self, items: Sequence[T]) -> None:
        """Queue ``items`` in order with one lock and at most one wake-up.

        Blocks while the bridge is full, as :meth:`push` does; never raises.
        """
        with self._lock:
            if self._unconsumed >= self._capacity and not self._closed:
                self._blocked += 1
                self._blocked_pushers += 1
                while self._unconsumed >= self._capacity and not self._closed:
                    self._not_full.wait()
                self._blocked_pushers -= 1
            if self._closed:
                self._dropped_closed += len(items)
                return
            self._incoming.extend(items)
            self._unconsumed += len(items)
            self._pushed += len(items)
            wake = not self._wake_pending
            self._wake_pending = True
        if wake:
            self._schedule_transfer()

    def _schedule_transfer(self) -> None:
        try:
            self._loop.call_soon_threadsafe(self._transfer)
        except RuntimeError:  # the loop is closed: nobody will read this bridge
            self.close()

    def callback(self) -> Callable[[T], None]:
        """The function to give zenoh as a callback (it only calls :meth:`push`)."""
        return self.push

    def feed(self, channel: Channel[S], convert: Callable[[S], T], name: str) -> None:
        """Start the thread that moves items from ``channel`` into this bridge.

        It takes what has piled up (up to :data:`FEED_BATCH`) after each wait,
        converts each item with ``convert`` (on that thread, holding the GIL once
        per batch) and hands the batch over with :meth:`push_many`. It ends when
        the channel closes (its subscriber undeclared, its session closed) or
        the bridge does; a daemon thread, so it never holds up the exit.
        """
        threading.Thread(
            target=self._read, args=(channel, convert), name=f"agentrt-feed {name}", daemon=True
        ).start()

    def _read(self, channel: Channel[S], convert: Callable[[S], T]) -> None:
        recv, try_recv = channel.recv, channel.try_recv
        while not self._closed:
            try:
                first = recv()
            except Exception:  # zenoh.ZError: the channel is closed and empty
                return
            raw = [first]
            while len(raw) < FEED_BATCH:
                try:
                    item = try_recv()
                except Exception:  # closed: the next recv ends the thread
                    item = None
                if item is None:
                    break
                raw.append(item)
            batch = []
            for item in raw:
                try:
                    batch.append(convert(item))
                except Exception:  # that sample alone is lost; the rest go on
                    _log.exception("bridge feed: a sample could not be converted; dropped")
            if batch:
                self.push_many(batch)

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
