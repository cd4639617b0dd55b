"""A bounded stream of directory events, shared by every transport."""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType
from typing import Generic, Self, TypeVar, final

from agentrt.transport._exceptions import ClosedResourceError, EndOfStream

__all__ = ["Subscription", "SubscriptionStats"]

T = TypeVar("T")


@final
@dataclass(frozen=True, slots=True)
class SubscriptionStats:
    """A snapshot of a subscription's counters.

    Attributes:
        capacity: the most items it keeps unread.
        queued: items waiting to be read.
        received: items the provider pushed, in total.
        dropped: items discarded because the buffer was full (oldest first).
    """

    capacity: int
    queued: int
    received: int
    dropped: int


@final
class Subscription(Generic[T]):
    """Events a transport pushes (white-page joins/leaves, new yellow-page entries).

    Consumers read with ``await receive()`` (blocks), ``receive_nowait()`` (never
    blocks, ``None`` when empty) or ``async for``; they close it with
    ``await aclose()`` or by leaving ``async with``. Providers (transport code)
    call :meth:`push` and :meth:`end` on the event-loop thread only.

    Overflow policy: the buffer holds ``capacity`` items; pushing into a full
    buffer drops the oldest unread item and counts it in
    :meth:`statistics`. Closing is explicit and two-sided: after the consumer's
    ``aclose`` every read raises :class:`ClosedResourceError`; after the
    provider's :meth:`end` the buffered items are still readable and then reads
    raise :class:`EndOfStream` (``async for`` just stops).
    """

    def __init__(self, capacity: int = 256, on_close: Callable[[], None] | None = None) -> None:
        """Create an open subscription.

        Args:
            capacity: the bound on unread items (at least 1).
            on_close: called once, on the loop, when the consumer closes it
                (a transport undeclares its listener there).
        """
        if capacity < 1:
            raise ValueError(f"capacity: expected >= 1, got {capacity}")
        self._items: deque[T] = deque()
        self._capacity = capacity
        self._received = 0
        self._dropped = 0
        self._waiter: asyncio.Future[None] | None = None
        self._closed = False
        self._ended = False
        self._on_close = on_close

    def push(self, item: T) -> None:
        """Provider side: add ``item`` (dropping the oldest when full)."""
        if self._closed or self._ended:
            return
        self._received += 1
        if len(self._items) >= self._capacity:
            self._items.popleft()
            self._dropped += 1
        self._items.append(item)
        self._wake()

    def end(self) -> None:
        """Provider side: no more items will be pushed."""
        self._ended = True
        self._wake()

    def _wake(self) -> None:
        waiter = self._waiter
        if waiter is not None and not waiter.done():
            waiter.set_result(None)

    async def receive(self) -> T:
        """Wait for and return the next item.

        Raises:
            ClosedResourceError: this side closed the subscription.
            EndOfStream: the provider ended it and the buffer is empty.
        """
        while True:
            if self._closed:
                raise ClosedResourceError("subscription closed")
            if self._items:
                return self._items.popleft()
            if self._ended:
                raise EndOfStream("subscription ended by its provider")
            self._waiter = asyncio.get_running_loop().create_future()
            try:
                await self._waiter
            finally:
                self._waiter = None

    def receive_nowait(self) -> T | None:
        """Return the next buffered item, or ``None`` when there is none.

        Raises:
            ClosedResourceError: this side closed the subscription.
        """
        if self._closed:
            raise ClosedResourceError("subscription closed")
        return self._items.popleft() if self._items else None

    def statistics(self) -> SubscriptionStats:
        """The current counters as a frozen snapshot."""
        return SubscriptionStats(self._capacity, len(self._items), self._received, self._dropped)

    async def aclose(self) -> None:
        """Close this side; idempotent. Buffered items are discarded."""
        if self._closed:
            return
        self._closed = True
        self._items.clear()
        self._wake()
        if self._on_close is not None:
            on_close, self._on_close = self._on_close, None
            on_close()

    def __aiter__(self) -> Self:
        return self

    async def __anext__(self) -> T:
        try:
            return await self.receive()
        except (EndOfStream, ClosedResourceError):
            raise StopAsyncIteration from None

    async def __aenter__(self) -> Self:
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        await self.aclose()
