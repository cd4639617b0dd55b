"""The supervisor: the only module that creates tasks, and the loops that drive work.

Every task of an agent runs inside that agent's task group (behaviours,
parallel children) or inside a scope that cancels it before returning
(deadline timers), and every agent task runs inside its container's task
group. Failures of user code stop here: they are logged with their traceback
and handled by the behaviour's :class:`~agentrt.behaviours.FailurePolicy`;
cancellation always propagates.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Coroutine
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from agentrt.agent import Agent
    from agentrt.behaviours.base import Behaviour
    from agentrt.clock import Clock


STEP_SLICE_S = 0.0005
"""How long a behaviour may run steps back to back before it yields to the loop.

Yielding after every step costs one event-loop pass (a selector poll) per
step, which dominates when a burst of messages is waiting; yielding once per
slice keeps the other behaviours and the transport running at least every
slice plus one step, while a burst is taken in one pass.
"""


def spawn(
    group: asyncio.TaskGroup, coro: Coroutine[object, object, None], name: str
) -> asyncio.Task[None]:
    """Start ``coro`` as a task of ``group`` (the one place tasks are created)."""
    return group.create_task(coro, name=name)


async def wait_or_deadline(future: asyncio.Future[None], clock: Clock, deadline: float) -> bool:
    """Wait for ``future`` or for ``clock`` to reach ``deadline``; True if ``future`` won.

    The timer is a task bounded by this call: it is cancelled before returning,
    on every path.
    """
    timer = asyncio.ensure_future(clock.sleep_until(deadline))
    try:
        await asyncio.wait((future, timer), return_when=asyncio.FIRST_COMPLETED)
    finally:
        if not timer.done():
            timer.cancel()
    return future.done()


class MoveOnAt:
    """Cancel the enclosed block when ``clock`` reaches ``deadline``; carry on after it.

    Like trio's ``move_on_at`` on the container's clock: after the block,
    :attr:`cancelled_caught` tells whether the deadline cut it short. Only the
    cancellation this scope caused is swallowed; any other propagates. Entered
    and exited in the same task.
    """

    def __init__(self, clock: Clock, deadline: float) -> None:
        self._clock = clock
        self._deadline = deadline
        self._task: asyncio.Task[object] | None = None
        self._timer: asyncio.Future[None] | None = None
        self._fired = False
        self.cancelled_caught = False

    async def _fire(self) -> None:
        await self._clock.sleep_until(self._deadline)
        assert self._task is not None
        self._fired = True
        self._task.cancel()

    async def __aenter__(self) -> MoveOnAt:
        self._task = asyncio.current_task()
        self._timer = asyncio.ensure_future(self._fire())
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: object,
    ) -> bool:
        assert self._timer is not None and self._task is not None
        if not self._timer.done():
            self._timer.cancel()
        if self._fired and self._task.uncancel() == 0 and exc_type is asyncio.CancelledError:
            self.cancelled_caught = True
            return True
        return False


def start_behaviour(agent: Agent, group: asyncio.TaskGroup, behaviour: Behaviour) -> None:
    """Run the root ``behaviour`` to its end as a task of ``group``."""
    agent._behaviour_started()
    task = spawn(group, _drive_root(agent, behaviour), name=f"{agent.aid}/{behaviour.name}")
    agent._track(task)


async def _drive_root(agent: Agent, behaviour: Behaviour) -> None:
    try:
        await drive(agent, behaviour)
    finally:
        agent._untrack()
        agent._behaviour_ended(behaviour)


def start_child(agent: Agent, group: asyncio.TaskGroup, behaviour: Behaviour) -> asyncio.Task[None]:
    """Run the sub-behaviour ``behaviour`` to its end as a task of ``group``."""
    agent._running += 1
    task = spawn(group, _drive_child(agent, behaviour), name=f"{agent.aid}/{behaviour.name}")
    agent._track(task)
    return task


async def _drive_child(agent: Agent, behaviour: Behaviour) -> None:
    try:
        await drive(agent, behaviour)
    finally:
        agent._running -= 1
        agent._untrack()


def start_agent(
    group: asyncio.TaskGroup, agent: Agent, ready: asyncio.Future[None]
) -> asyncio.Task[None]:
    """Run ``agent`` as a task of its container's ``group``."""
    task = spawn(group, run_agent(agent, ready), name=str(agent.aid))
    agent._main_task = task
    return task


async def drive(agent: Agent, behaviour: Behaviour) -> None:
    """Run ``behaviour`` to its end in the current task, applying its failure policy.

    Returns when the behaviour finished, was killed or failed; never raises an
    ``Exception`` (``CancelledError`` and other ``BaseException`` propagate).
    """
    from agentrt.behaviours.base import FailurePolicy

    task = asyncio.current_task()
    assert task is not None
    outer_task = behaviour._task
    behaviour._task = task
    try:
        while True:
            try:
                await _run(agent, behaviour)
                return
            except asyncio.CancelledError:
                if behaviour._kill_cancels == 0:
                    raise
                remaining = 0
                for _ in range(behaviour._kill_cancels):
                    remaining = task.uncancel()
                behaviour._kill_cancels = 0
                if remaining > 0:
                    raise
                # Killed from outside while waiting: end normally.
                try:
                    await behaviour.on_end()
                except Exception as exc:
                    agent.log.error("on_end failed", behaviour=behaviour.name, exc_info=exc)
                return
            except Exception as exc:
                behaviour.error = exc
                behaviour.exit_code = behaviour.FAILED
                agent.log.error(
                    "behaviour failed",
                    behaviour=behaviour.name,
                    policy=behaviour.on_failure.value,
                    exc_info=exc,
                )
                policy = behaviour.on_failure
                if policy is FailurePolicy.RESTART and behaviour.restarts < behaviour.max_restarts:
                    behaviour.restarts += 1
                    behaviour.reset()
                    continue
                if policy is FailurePolicy.STOP_AGENT:
                    agent._request_delete()
                return
    finally:
        behaviour._task = outer_task
        behaviour._ended.set()


async def _run(agent: Agent, behaviour: Behaviour) -> None:
    await behaviour.on_start()
    first = True
    now = time.perf_counter
    slice_end = now() + STEP_SLICE_S
    while not behaviour.done:
        # Yield to the loop (fairness) once the behaviour has run steps back to back
        # for a slice, not between every two steps: a burst of waiting messages is
        # then taken in one loop pass. A step that waited for a message gave the
        # loop its turn, so it starts a new slice. Suspension and deletion are
        # still checked between every two steps.
        if first and agent._may_step_now():
            first = False
        else:
            waited = behaviour._waited
            yielded = waited or now() < slice_end
            # The fast path of _checkpoint(yielded=True): no coroutine per step.
            if not (yielded and agent._may_step_now()) and not await agent._checkpoint(
                yielded=yielded
            ):
                return
            if waited or not yielded:
                slice_end = now() + STEP_SLICE_S
        behaviour._waited = False
        await behaviour.step()
    await behaviour.on_end()


async def run_agent(agent: Agent, ready: asyncio.Future[None]) -> None:
    """The body of an agent's task: setup, behaviours, lifecycle control, takedown.

    ``ready`` is resolved once ``setup`` returned (or set to its exception), so
    ``Container.start`` returns only when the agent is running. Takedown,
    unbinding and deregistering happen exactly once, on every exit path.
    """
    from agentrt._exceptions import AgentSetupError

    setup_ok = False
    try:
        async with asyncio.TaskGroup() as group:
            try:
                await agent.setup()
            except Exception as exc:
                agent.log.error("setup failed", exc_info=exc)
                error = AgentSetupError(f"agent {agent.aid}: setup raised {exc!r}")
                error.__cause__ = exc
                ready.set_exception(error)
                return
            setup_ok = True
            agent._open(group)
            ready.set_result(None)
            await agent._control_loop()
            agent._cancel_behaviours()
    except Exception as exc:  # a bug in the runtime, not in user code
        agent.log.error("agent runtime error", exc_info=exc)
    finally:
        if not ready.done():
            ready.cancel()
        await agent._close(run_takedown=setup_ok)
