"""The agent: identity, lifecycle, behaviours, messaging."""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

import structlog

from agentrt import _supervisor
from agentrt._exceptions import AgentStateError
from agentrt._latch import Latch
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.template import MessageTemplate
from agentrt.mailbox import Mailbox, MailboxStats
from agentrt.pages import AgentAMS, AgentDF
from agentrt.state import AgentState
from agentrt.transport.base import Transport, undeliverable
from agentrt.transport.directory import AMSEntry

if TYPE_CHECKING:
    from agentrt.behaviours.base import Behaviour
    from agentrt.clock import Clock

__all__ = ["Agent"]

_NO_ARGUMENTS: Mapping[str, object] = MappingProxyType({})


@dataclass(frozen=True, slots=True)
class _Host:
    """What the container hands an agent it starts."""

    transport: Transport
    clock: Clock
    container: str
    forget: Callable[[Agent], None]


class Agent:
    """An autonomous agent: override :meth:`setup` and :meth:`takedown`, add behaviours.

    ::

        class Greeter(Agent):
            async def setup(self) -> None:
                self.add_behaviour(Hello())

        async with Container(platform="demo") as container:
            await container.start(Greeter("greeter"))

    Lifecycle (:class:`AgentState`): ``INITIATED`` until a container starts it;
    ``ACTIVE`` from just before ``setup`` runs; ``SUSPENDED`` between
    :meth:`suspend` and :meth:`resume` (no behaviour runs, messages are kept);
    ``WAITING`` when every running behaviour is blocked; ``DELETED`` at the
    end. Deleting cancels every behaviour at its current wait and then runs
    :meth:`takedown` exactly once; the agent leaves the white and yellow pages.

    All methods are called on the container's event loop.
    """

    takedown_timeout: float = 10.0
    """Seconds (on the container's clock) :meth:`takedown` may take before it is cut
    short, so one stuck agent cannot hang its container's shutdown."""

    def __init__(self, name: str, *, mailbox_size: int = 1000, **arguments: object) -> None:
        """Create an agent (not yet started).

        Args:
            name: the local name; its AID is ``name@platform`` once started.
            mailbox_size: the bound of each mailbox queue (see :mod:`agentrt.mailbox`).
            **arguments: free start-up arguments, read back as :attr:`arguments`.
        """
        self._aid = AID(name)
        self.arguments: Mapping[str, object] = (
            MappingProxyType(dict(arguments)) if arguments else _NO_ARGUMENTS
        )
        self._state = AgentState.INITIATED
        self._mailbox = Mailbox(
            mailbox_size, on_drop=self._log_drop, on_template_error=self._log_template_error
        )
        self._behaviours: list[Behaviour] = []
        self._pending: list[Behaviour] = []
        self._group: asyncio.TaskGroup | None = None
        self._tasks: set[asyncio.Task[None]] = set()
        self._main_task: asyncio.Task[None] | None = None
        self._running = 0
        self._blocked = 0
        self._control = asyncio.Event()
        self._resumed = Latch(True)
        self._finished = Latch()
        self._delete_requested = False
        self._published = AgentState.ACTIVE
        self._host: _Host | None = None
        self._log: structlog.typing.FilteringBoundLogger | None = None
        self._ams: AgentAMS | None = None
        self._df: AgentDF | None = None

    # ------------------------------------------------------------------ hooks

    async def setup(self) -> None:
        """Called once when the agent starts, before its behaviours run."""

    async def takedown(self) -> None:
        """Called once when the agent is deleted, after its behaviours were cancelled."""

    # ------------------------------------------------------------- properties

    @property
    def aid(self) -> AID:
        """The agent's identifier (``name@platform`` once started)."""
        return self._aid

    @property
    def log(self) -> structlog.typing.FilteringBoundLogger:
        """A structlog logger bound to this agent (``agent="name@platform"``).

        Bound on first use, so agents that never log cost no logger.
        """
        log = self._log
        if log is None:
            log = self._log = structlog.get_logger("agentrt.agent").bind(agent=str(self._aid))
        return log

    @property
    def ams(self) -> AgentAMS:
        """The white pages, as this agent sees them."""
        ams = self._ams
        if ams is None:
            ams = self._ams = AgentAMS(self)
        return ams

    @property
    def df(self) -> AgentDF:
        """The yellow pages, as this agent sees them."""
        df = self._df
        if df is None:
            df = self._df = AgentDF(self)
        return df

    @property
    def name(self) -> str:
        """The agent's local name."""
        return self._aid.name

    @property
    def state(self) -> AgentState:
        """The lifecycle state now (see the class docstring)."""
        state = self._state
        if state is AgentState.ACTIVE and self._running and self._blocked >= self._running:
            return AgentState.WAITING
        return state

    @property
    def clock(self) -> Clock:
        """The clock of the hosting container.

        Raises:
            AgentStateError: before the agent is started.
        """
        return self._require_host().clock

    @property
    def behaviours(self) -> tuple[Behaviour, ...]:
        """The behaviours added and not yet ended, in the order added."""
        return tuple(b for b in self._behaviours if not b._ended.is_set())

    def mailbox_statistics(self) -> MailboxStats:
        """The mailbox counters (queued, received, dropped) as a frozen snapshot."""
        return self._mailbox.statistics()

    # -------------------------------------------------------------- behaviours

    def add_behaviour(self, behaviour: Behaviour, template: MessageTemplate | None = None) -> None:
        """Add ``behaviour``; it starts at once (after ``setup`` when added during it).

        Args:
            behaviour: a behaviour not added anywhere before.
            template: the messages routed to it; ``None`` makes it receive the
                messages that no routed behaviour's template matches.

        Raises:
            AgentStateError: when the agent is deleted or the behaviour is taken.
        """
        if self._state is AgentState.DELETED or self._delete_requested:
            raise AgentStateError(f"agent {self.aid} is deleted")
        if behaviour._agent is not None or behaviour._parent is not None:
            raise AgentStateError(f"behaviour {behaviour.name} was added before")
        behaviour._attach(self)
        if template is not None:
            behaviour._inbox = self._mailbox.add_route(template)
        self._behaviours.append(behaviour)
        if self._group is not None:
            self._start(behaviour)
        else:
            self._pending.append(behaviour)

    def remove_behaviour(self, behaviour: Behaviour) -> None:
        """Stop ``behaviour`` (as :meth:`Behaviour.kill`) and forget it.

        Its unread messages that no other route takes stay in the agent's
        kept queue.
        """
        if behaviour not in self._behaviours:
            raise ValueError(f"behaviour {behaviour.name} does not belong to agent {self.aid}")
        self._behaviours.remove(behaviour)
        if behaviour in self._pending:
            self._pending.remove(behaviour)
        behaviour.kill()
        self._drop_route(behaviour)

    def _start(self, behaviour: Behaviour) -> None:
        assert self._group is not None
        _supervisor.start_behaviour(self, self._group, behaviour)

    def _drop_route(self, behaviour: Behaviour) -> None:
        if behaviour._inbox is not None:
            self._mailbox.remove_route(behaviour._inbox)
            behaviour._inbox = None

    # -------------------------------------------------------------- messaging

    async def send(self, msg: ACLMessage) -> None:
        """Send ``msg``: fill a missing sender, qualify bare receiver names, deliver.

        Receivers without a platform are taken to be on this agent's platform.
        For each receiver that does not exist, the sender gets a FIPA
        ``FAILURE`` from the AMS (see :func:`agentrt.transport.undeliverable`).

        Raises:
            AgentStateError: before the agent is started.
            ValueError: when the message has no receivers.
        """
        transport = self._require_transport()
        me = self._aid
        receivers = msg.receivers
        if not receivers:
            raise ValueError("send: the message has no receivers")
        # At most one new message per send: the fill-in is on every message's path.
        for receiver in receivers:
            if receiver.platform is None:
                platform = me.platform or ""
                qualified = tuple(r.with_platform(platform) for r in receivers)
                msg = msg.replace(sender=msg.sender or me, receivers=qualified)
                break
        else:
            if msg.sender is None:
                msg = msg.with_sender(me)
        missing = await transport.send(msg)
        for receiver in missing:
            self.log.warning("no such agent", receiver=str(receiver))
            failure = undeliverable(msg, receiver)
            if msg.sender == me:
                self._mailbox.deliver(failure)
            else:
                await transport.send(failure)

    # --------------------------------------------------------------- lifecycle

    def suspend(self) -> None:
        """Stop running behaviours (at their next wait or step boundary); keep messages.

        Raises:
            AgentStateError: when the agent is not running.
        """
        if self._state is AgentState.SUSPENDED:
            return
        if self._state is not AgentState.ACTIVE or self._delete_requested:
            raise AgentStateError(f"cannot suspend agent {self.aid} in state {self.state.name}")
        self._state = AgentState.SUSPENDED
        self._mailbox.suspend()
        self._resumed.clear()
        self._control.set()

    def resume(self) -> None:
        """Run the behaviours again, starting with the messages that waited."""
        if self._state is not AgentState.SUSPENDED:
            return
        self._state = AgentState.ACTIVE
        self._mailbox.resume()
        self._resumed.set()
        self._control.set()

    async def delete(self) -> None:
        """Delete the agent; idempotent.

        Called from outside the agent, it returns once ``takedown`` has run.
        Called from the agent's own code (a behaviour, ``setup``), it returns
        at once and the calling behaviour is cancelled at its next wait.
        """
        if self._state is AgentState.INITIATED:
            self._state = AgentState.DELETED
            self._finished.set()
            return
        self._request_delete()
        current = asyncio.current_task()
        if current is self._main_task or current in self._tasks:
            return
        await self._finished.wait()

    async def wait_deleted(self) -> None:
        """Wait until the agent is deleted and its takedown has run."""
        await self._finished.wait()

    # ------------------------------------------------- runtime (container side)

    def _attach(
        self,
        transport: Transport,
        clock: Clock,
        platform: str,
        container: str,
        forget: Callable[[Agent], None],
    ) -> None:
        if self._state is not AgentState.INITIATED or self._host is not None:
            raise AgentStateError(f"agent {self.aid} was started before")
        self._aid = AID(self._aid.name, platform)
        self._host = _Host(transport, clock, container, forget)
        self._log = None

    def _detach(self) -> None:
        self._host = None
        self._aid = AID(self._aid.name)
        self._log = None

    def _require_host(self) -> _Host:
        host = self._host
        if host is None:
            raise AgentStateError(f"agent {self.aid} is not started")
        return host

    def _require_transport(self) -> Transport:
        return self._require_host().transport

    def _track(self, task: asyncio.Task[None]) -> None:
        """Count ``task`` as the agent's until it calls :meth:`_untrack` at its end."""
        self._tasks.add(task)

    def _untrack(self) -> None:
        task = asyncio.current_task()
        if task is not None:
            self._tasks.discard(task)

    def _open(self, group: asyncio.TaskGroup) -> None:
        self._group = group
        pending, self._pending = self._pending, []
        for behaviour in pending:
            self._start(behaviour)

    def _behaviour_started(self) -> None:
        self._running += 1

    def _behaviour_ended(self, behaviour: Behaviour) -> None:
        self._running -= 1
        if behaviour in self._behaviours:
            self._behaviours.remove(behaviour)
            self._drop_route(behaviour)

    async def _wait_resumed(self) -> None:
        """Return at once unless suspended; then when resumed (or deletion is asked)."""
        if self._state is AgentState.SUSPENDED:
            await self._resumed.wait()

    def _may_step_now(self) -> bool:
        """Whether a behaviour may take a step without waiting (not suspended or deleted)."""
        return self._state is not AgentState.SUSPENDED and not self._delete_requested

    async def _checkpoint(self, yielded: bool = False) -> bool:
        """Between steps: yield, wait out a suspension; False once deletion is asked.

        Args:
            yielded: no pass is needed now: the step just ended gave the loop
                a turn (it waited for a message), or the behaviour is still
                within its step slice (see ``_supervisor.STEP_SLICE_S``), which
                is what keeps behaviours fair.
        """
        if self._delete_requested:
            return False
        if self._state is AgentState.SUSPENDED:
            await self._resumed.wait()
        elif not yielded:
            await asyncio.sleep(0)
        return not self._delete_requested

    def _request_delete(self) -> None:
        self._delete_requested = True
        self._resumed.set()
        self._control.set()

    async def _control_loop(self) -> None:
        """Publish suspend/resume to the white pages until deletion is asked."""
        host = self._require_host()
        while True:
            await self._control.wait()
            self._control.clear()
            if self._delete_requested:
                return
            suspended = self._state is AgentState.SUSPENDED
            state = AgentState.SUSPENDED if suspended else AgentState.ACTIVE
            if state is not self._published:
                self._published = state
                try:
                    await host.transport.ams.modify(AMSEntry(self._aid, state, host.container))
                except Exception as exc:
                    self.log.error("white pages update failed", exc_info=exc)

    def _cancel_behaviours(self) -> None:
        for task in list(self._tasks):
            task.cancel()

    async def _close(self, run_takedown: bool) -> None:
        """Takedown, leave the pages, close the inbox; exactly once."""
        self._group = None
        self._delete_requested = True
        host = self._host
        if run_takedown and host is not None:
            clock = host.clock
            deadline = clock.now() + self.takedown_timeout
            try:
                async with _supervisor.MoveOnAt(clock, deadline) as scope:
                    await self.takedown()
                if scope.cancelled_caught:
                    self.log.error("takedown timed out", seconds=self.takedown_timeout)
            except Exception as exc:
                self.log.error("takedown failed", exc_info=exc)
        if host is not None:
            try:
                await host.transport.unbind(self._aid)
                await host.transport.ams.deregister(self._aid)
                await host.transport.df.deregister(self._aid)
            except Exception as exc:
                self.log.error("leaving the platform failed", exc_info=exc)
        self._state = AgentState.DELETED
        if host is not None:
            host.forget(self)
        self._finished.set()

    def _log_drop(self, msg: ACLMessage) -> None:
        self.log.warning(
            "mailbox full: dropped the oldest message",
            performative=msg.performative.value,
            sender=str(msg.sender),
        )

    def _log_template_error(self, template: MessageTemplate, exc: Exception) -> None:
        self.log.error("message template raised", template=repr(template), exc_info=exc)

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.aid} {self.state.name}>"
