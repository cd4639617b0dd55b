"""Composite behaviours: children one after another, or all at once."""

from __future__ import annotations

import asyncio
from enum import Enum
from typing import Final, final

from agentrt import _supervisor
from agentrt.behaviours.base import Behaviour, FailurePolicy

__all__ = ["WHEN_ALL", "WHEN_ANY", "ParallelBehaviour", "SequentialBehaviour", "When"]


class _Composite(Behaviour):
    def __init__(
        self,
        *,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        self._subs: list[Behaviour] = []

    def add_sub_behaviour(self, behaviour: Behaviour) -> None:
        """Add a child; it shares this behaviour's messages (its root's route)."""
        behaviour._adopt(self)
        if self._agent is not None:
            behaviour._attach(self._agent)
        self._subs.append(behaviour)

    @property
    def sub_behaviours(self) -> tuple[Behaviour, ...]:
        """The children, in the order added."""
        return tuple(self._subs)

    def _children(self) -> tuple[Behaviour, ...]:
        return tuple(self._subs)


class SequentialBehaviour(_Composite):
    """Runs its children one after another, each to its end; then ends.

    Its exit code is the last child's. A child that fails ends (per its own
    policy) and the sequence goes on with the next.
    """

    def __init__(
        self,
        *,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create an empty sequence (see :class:`Behaviour` for the arguments)."""
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        self._index = 0

    async def step(self) -> None:
        """Run the next child to its end."""
        if self._index >= len(self._subs):
            self._finished = True
            return
        child = self._subs[self._index]
        child.reset()
        await _supervisor.drive(self.agent, child)
        self.exit_code = child.exit_code
        self._index += 1
        if self._index >= len(self._subs):
            self._finished = True

    def reset(self) -> None:
        """Back to the first child."""
        super().reset()
        self._index = 0


@final
class When(Enum):
    """When a :class:`ParallelBehaviour` ends."""

    ALL = "all"
    """When every child has ended."""
    ANY = "any"
    """When the first child ends; the others are killed."""


WHEN_ALL: Final = When.ALL
"""End a :class:`ParallelBehaviour` when every child has ended."""
WHEN_ANY: Final = When.ANY
"""End a :class:`ParallelBehaviour` when its first child ends."""


class ParallelBehaviour(_Composite):
    """Runs its children concurrently, each in its own task of the agent.

    With ``when=WHEN_ALL`` it ends when all have ended (exit code 0, or
    ``Behaviour.FAILED`` when any child failed); with ``WHEN_ANY`` when the
    first ends, killing the rest (exit code: the first child's).
    :attr:`first_ended` names that first child.
    """

    def __init__(
        self,
        when: When = WHEN_ALL,
        *,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create an empty parallel behaviour ending per ``when``."""
        super().__init__(name=name, on_failure=on_failure, max_restarts=max_restarts)
        self.when = when
        self.first_ended: Behaviour | None = None

    async def step(self) -> None:
        """Run every child; return per ``when``."""
        agent = self.agent
        children = list(self._subs)
        for child in children:
            child.reset()
        self.first_ended = None

        def ended(child: Behaviour) -> None:
            if self.first_ended is None:
                self.first_ended = child
                if self.when is When.ANY:
                    for other in children:
                        if other is not child:
                            other.kill()

        agent._blocked += 1  # this task only waits for its children (they count themselves)
        try:
            async with asyncio.TaskGroup() as group:
                for child in children:
                    task = _supervisor.start_child(agent, group, child)
                    task.add_done_callback(lambda _, c=child: ended(c))  # type: ignore[misc]
        finally:
            agent._blocked -= 1
        if self.when is When.ANY and self.first_ended is not None:
            self.exit_code = self.first_ended.exit_code
        else:
            failed = any(c.error is not None for c in children)
            self.exit_code = Behaviour.FAILED if failed else 0
        self._finished = True
