"""A cheap awaitable flag for objects that exist by the ten thousand."""

from __future__ import annotations

import asyncio
from typing import final


@final
class Latch:
    """Like :class:`asyncio.Event`, but it allocates the event only when someone waits.

    An agent or behaviour that nobody waits on then costs one small object
    instead of an event and its waiter queue. ``clear()`` keeps an event that
    is still being waited on, so no waiter is ever lost.
    """

    __slots__ = ("_set", "_event")

    def __init__(self, value: bool = False) -> None:
        self._set = value
        self._event: asyncio.Event | None = None

    def is_set(self) -> bool:
        """Whether the flag is set."""
        return self._set

    def set(self) -> None:
        """Set the flag and wake every waiter."""
        self._set = True
        event = self._event
        if event is not None:
            event.set()

    def clear(self) -> None:
        """Unset the flag."""
        self._set = False
        event = self._event
        if event is not None and event.is_set():
            self._event = None

    async def wait(self) -> None:
        """Return once the flag is set."""
        if self._set:
            return
        event = self._event
        if event is None:
            event = self._event = asyncio.Event()
        await event.wait()
