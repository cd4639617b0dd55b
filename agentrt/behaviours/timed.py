"""Cadences in time: periodic ticks and a single wake-up, on the container's clock."""

from __future__ import annotations

import math

from agentrt.behaviours.base import Behaviour, FailurePolicy

__all__ = ["TickerBehaviour", "WakerBehaviour"]


class TickerBehaviour(Behaviour):
    """Calls :meth:`on_tick` every ``period`` seconds until killed.

    Ticks are at fixed times ``t0 + k * period`` (``t0`` = ``start_at``, or
    one period after the behaviour starts), so slow ticks do not make the
    schedule drift. Ticks that fall due while the agent is suspended, or while
    an earlier tick overran, are skipped: after them the next tick is the
    first scheduled time still in the future; :attr:`ticks` counts the ticks
    that ran.
    """

    def __init__(
        self,
        period: float,
        *,
        start_at: float | None = None,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create a ticker.

        Args:
            period: seconds between ticks (> 0) on the container's clock.
            start_at: the clock time of the first tick (default: one period
                after the behaviour starts).
            name: for logs.
            on_failure: see :class:`FailurePolicy`.
            max_restarts: see :class:`FailurePolicy`.
        """
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        if not period > 0:
            raise ValueError(f"period: expected > 0 seconds, got {period}")
        self.period = period
        self.start_at = start_at
        self.ticks = 0
        self._next: float | None = None

    async def on_tick(self) -> None:
        """The periodic work (override)."""
        raise NotImplementedError(f"{type(self).__name__} must define on_tick()")

    async def step(self) -> None:
        """Wait for the next tick time, then tick."""
        clock = self.clock
        if self._next is None:
            self._next = self.start_at if self.start_at is not None else clock.now() + self.period
        await self.sleep_until(self._next)
        if not await self.agent._checkpoint() or self.done:
            return
        self.ticks += 1
        await self.on_tick()
        self._next += self.period
        now = clock.now()
        if self._next <= now:
            self._next += (math.floor((now - self._next) / self.period) + 1) * self.period

    def reset(self) -> None:
        """Start the schedule again from the next start."""
        super().reset()
        self._next = None


class WakerBehaviour(Behaviour):
    """Calls :meth:`on_wake` once, after ``delay`` seconds or at clock time ``at``.

    The delay counts from when the behaviour starts running.
    """

    def __init__(
        self,
        delay: float | None = None,
        *,
        at: float | None = None,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create a waker; give exactly one of ``delay`` and ``at``.

        Raises:
            ValueError: when both or neither are given, or ``delay`` < 0.
        """
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        if (delay is None) == (at is None):
            raise ValueError("WakerBehaviour: expected exactly one of delay= and at=")
        if delay is not None and delay < 0:
            raise ValueError(f"delay: expected >= 0 seconds, got {delay}")
        self.delay = delay
        self.at = at
        self.woke_at: float | None = None
        self._deadline: float | None = None

    async def on_wake(self) -> None:
        """The work to do at wake-up time (override)."""
        raise NotImplementedError(f"{type(self).__name__} must define on_wake()")

    async def step(self) -> None:
        """Wait for the wake-up time, wake, finish."""
        clock = self.clock
        if self._deadline is None:
            self._deadline = self.at if self.at is not None else clock.now() + (self.delay or 0.0)
        await self.sleep_until(self._deadline)
        if not await self.agent._checkpoint() or self.done:
            return
        self.woke_at = clock.now()
        await self.on_wake()
        self._finished = True

    def reset(self) -> None:
        """Wait again, from the next start."""
        super().reset()
        self._deadline = None
