"""The two basic cadences: run once, run forever."""

from __future__ import annotations

from agentrt.behaviours.base import Behaviour

__all__ = ["CyclicBehaviour", "OneShotBehaviour"]


class OneShotBehaviour(Behaviour):
    """Runs :meth:`run` once, then ends."""

    async def run(self) -> None:
        """The behaviour's work (override)."""
        raise NotImplementedError(f"{type(self).__name__} must define run()")

    async def step(self) -> None:
        """Run once and finish."""
        await self.run()
        self._finished = True


class CyclicBehaviour(Behaviour):
    """Runs :meth:`run` again and again until killed (or the agent is deleted).

    A cyclic behaviour usually starts ``run`` with ``await self.receive()``,
    which blocks until a message comes; the runtime yields at least once per
    0.5 ms of back-to-back rounds, so even a ``run`` that never awaits cannot
    starve other behaviours.
    """

    async def run(self) -> None:
        """One round of the behaviour's work (override)."""
        raise NotImplementedError(f"{type(self).__name__} must define run()")

    async def step(self) -> None:
        """One round."""
        await self.run()
