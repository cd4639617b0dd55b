"""The behaviour base class: hooks, exit codes, kill, receive and send."""

from __future__ import annotations

import asyncio
import functools
from enum import Enum
from typing import TYPE_CHECKING, ClassVar, final

from agentrt import _supervisor
from agentrt._exceptions import AgentStateError
from agentrt._latch import Latch
from agentrt.acl.message import ACLMessage
from agentrt.acl.template import MessageTemplate

if TYPE_CHECKING:
    from agentrt.agent import Agent
    from agentrt.clock import Clock
    from agentrt.mailbox import Inbox

__all__ = ["Behaviour", "FailurePolicy"]


@final
class FailurePolicy(Enum):
    """What the runtime does when a behaviour's code raises.

    In every case the exception is logged with its traceback, kept in
    :attr:`Behaviour.error`, and the agent's other behaviours keep running.
    """

    RECORD = "record"
    """End the behaviour with ``exit_code = Behaviour.FAILED`` (the default)."""
    RESTART = "restart"
    """Reset and run it again from ``on_start``, at most ``max_restarts`` times;
    after that, as ``RECORD``."""
    STOP_AGENT = "stop-agent"
    """End the behaviour as ``RECORD`` does and delete the agent."""


class Behaviour:
    """A unit of an agent's work, driven by the runtime on the agent's task group.

    Subclass one of the kinds (:class:`OneShotBehaviour`,
    :class:`CyclicBehaviour`, ...) and override its user hook (``run``,
    ``on_tick`` or ``on_wake``) plus, optionally, ``on_start`` and ``on_end``.
    The runtime owns the loop: it calls ``on_start`` once, then :meth:`step`
    until :attr:`done`, then ``on_end``; it yields to the other behaviours
    whenever a step waited or steps have run back to back for a slice
    (``STEP_SLICE_S``, 0.5 ms), so no behaviour can starve the rest while a
    burst of queued messages costs one loop pass per slice, not per message;
    it stops at a step boundary while the agent is suspended.

    Invariants: a behaviour belongs to at most one agent, once; ``on_end`` runs
    once per normal end (finished or killed), never after a failure or when
    the agent is deleted (use ``try/finally`` in ``run`` for cleanup that must
    always happen). Cancellation always propagates.
    """

    FAILED: ClassVar[int] = -1
    """The exit code of a behaviour whose code raised."""

    def __init__(
        self,
        *,
        name: str | None = None,
        on_failure: FailurePolicy = FailurePolicy.RECORD,
        max_restarts: int = 3,
    ) -> None:
        """Create a detached behaviour.

        Args:
            name: for logs (default: the class name).
            on_failure: what happens when its code raises.
            max_restarts: the restart budget under ``FailurePolicy.RESTART``.
        """
        self.name = name if name is not None else type(self).__name__
        self.on_failure = on_failure
        self.max_restarts = max_restarts
        self.exit_code: int = 0
        self.error: Exception | None = None
        self.restarts = 0
        self._agent: Agent | None = None
        self._parent: Behaviour | None = None
        self._inbox: Inbox | None = None
        self._finished = False
        self._killed = False
        self._kill_cancels = 0
        self._task: asyncio.Task[None] | None = None
        self._ended = Latch()
        self._waited = False
        """Set when the current step suspended in :meth:`receive` (so it yielded)."""

    # ------------------------------------------------------------------ hooks

    async def on_start(self) -> None:
        """Called once before the first step (and again after a restart)."""

    async def on_end(self) -> None:
        """Called once after the last step, when the behaviour ended normally."""

    async def step(self) -> None:
        """One unit of work; each kind defines it and the runtime calls it until done."""
        raise NotImplementedError(f"{type(self).__name__} defines no step()")

    def reset(self) -> None:
        """Make the behaviour runnable again from the start (used by restarts and FSMs)."""
        self._finished = False
        self._killed = False
        self._kill_cancels = 0
        self.exit_code = 0
        self.error = None
        self._ended.clear()

    # ---------------------------------------------------------------- control

    @property
    def agent(self) -> Agent:
        """The agent this behaviour belongs to.

        Raises:
            AgentStateError: when it has not been added to an agent.
        """
        agent = self._agent
        if agent is None:
            raise AgentStateError(f"behaviour {self.name} is not added to an agent")
        return agent

    @property
    def clock(self) -> Clock:
        """The clock of the agent's container."""
        return self.agent.clock

    @property
    def done(self) -> bool:
        """Whether it has finished or been killed."""
        return self._finished or self._killed

    @property
    def template(self) -> MessageTemplate | None:
        """The template routing messages to it (``None``: it takes the kept ones)."""
        root = self._root()
        return root._inbox.template if root._inbox is not None else None

    def kill(self, exit_code: int | None = None) -> None:
        """End the behaviour, with ``exit_code`` when given.

        From its own code, it ends when the current step returns. From
        elsewhere, a pending wait inside it (``receive``, a tick) is cancelled
        and it ends at once. ``on_end`` then runs. Killing a done behaviour
        does nothing.
        """
        if self.done:
            return
        if exit_code is not None:
            self.exit_code = exit_code
        self._killed = True
        task = self._task
        if task is not None and not task.done() and task is not asyncio.current_task():
            self._kill_cancels += 1
            task.cancel()

    async def wait_ended(self) -> None:
        """Wait until the behaviour has ended (finished, killed or failed)."""
        await self._ended.wait()

    async def sleep_until(self, deadline: float) -> None:
        """Sleep on the container's clock until ``deadline`` (counts as waiting).

        When the agent is suspended at that time, it returns once resumed.
        """
        agent = self.agent
        agent._blocked += 1
        try:
            await agent.clock.sleep_until(deadline)
            await agent._wait_resumed()
        finally:
            agent._blocked -= 1

    async def sleep(self, delay: float) -> None:
        """Sleep ``delay`` seconds on the container's clock (counts as waiting)."""
        await self.sleep_until(self.agent.clock.now() + delay)

    # -------------------------------------------------------------- messaging

    # The timeout runs on the container's clock, which asyncio.timeout cannot follow.
    async def receive(
        self,
        timeout: float | None = None,  # noqa: ASYNC109
        template: MessageTemplate | None = None,
    ) -> ACLMessage | None:
        """Wait for the next message for this behaviour.

        Messages come from the behaviour's route (see :meth:`Agent.add_behaviour`;
        a sub-behaviour shares its root's). ``timeout`` is in seconds of the
        container's clock: ``None`` waits as long as it takes, so the result is
        ``None`` only when a given timeout passes first. While the agent is
        suspended it returns nothing: it waits for the resume.

        ``template`` narrows the call to the first waiting message it matches, as
        JADE's ``receive(MessageTemplate)`` does; messages it does not match stay
        queued, in order, for later calls.
        """
        mailbox = self.agent._mailbox
        inbox = self._root_inbox()
        if template is None:
            msg = mailbox.receive_nowait(inbox)
        else:
            msg = mailbox.take_matching(inbox, template)
        if msg is not None:
            return msg
        return await self._wait_for_message(inbox, template, timeout)

    async def _wait_for_message(
        self, inbox: Inbox, template: MessageTemplate | None, wait_s: float | None
    ) -> ACLMessage | None:
        agent = self.agent
        mailbox = agent._mailbox
        if template is None:
            take = functools.partial(mailbox.receive_nowait, inbox)
            wait, forget = mailbox.add_waiter, mailbox.discard_waiter
        else:
            take = functools.partial(mailbox.take_matching, inbox, template)
            wait, forget = mailbox.add_watcher, mailbox.discard_watcher
        deadline = None if wait_s is None else agent.clock.now() + wait_s
        agent._blocked += 1
        try:
            while True:
                waiter = wait(inbox)
                self._waited = True  # the step yields to the loop here
                try:
                    if deadline is None:
                        await waiter
                    elif not await _supervisor.wait_or_deadline(waiter, agent.clock, deadline):
                        forget(inbox, waiter)
                        await agent._wait_resumed()
                        return take()
                except BaseException:
                    forget(inbox, waiter)
                    raise
                msg = take()
                if msg is not None:
                    return msg
        finally:
            agent._blocked -= 1

    def receive_nowait(self) -> ACLMessage | None:
        """The next message for this behaviour if one is waiting, else ``None``."""
        return self.agent._mailbox.receive_nowait(self._root_inbox())

    async def send(self, msg: ACLMessage) -> None:
        """Send ``msg`` from the agent (see :meth:`Agent.send`)."""
        await self.agent.send(msg)

    # --------------------------------------------------------------- internal

    def _root(self) -> Behaviour:
        node = self
        while node._parent is not None:
            node = node._parent
        return node

    def _root_inbox(self) -> Inbox:
        inbox = self._root()._inbox
        if inbox is None:
            return self.agent._mailbox.kept
        return inbox

    def _adopt(self, parent: Behaviour) -> None:
        """Make this a sub-behaviour of ``parent`` (composites call this)."""
        if self._parent is not None or self._agent is not None:
            raise AgentStateError(f"behaviour {self.name} already belongs to another")
        self._parent = parent

    def _attach(self, agent: Agent) -> None:
        if self._agent is not None and self._agent is not agent:
            raise AgentStateError(f"behaviour {self.name} already belongs to another agent")
        self._agent = agent
        for child in self._children():
            child._attach(agent)

    def _children(self) -> tuple[Behaviour, ...]:
        """Sub-behaviours (composites override)."""
        return ()

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r} done={self.done} exit_code={self.exit_code}>"
