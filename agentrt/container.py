"""The container: the in-process host of agents."""

from __future__ import annotations

import asyncio
import secrets
from collections.abc import Mapping
from enum import Enum
from types import MappingProxyType, TracebackType
from typing import Self, TypeVar, final

from agentrt import _supervisor
from agentrt._exceptions import AgentStateError
from agentrt.agent import Agent
from agentrt.clock import Clock, RealClock
from agentrt.state import AgentState
from agentrt.transport.base import Transport
from agentrt.transport.directory import AMSEntry
from agentrt.transport.memory import InMemoryTransport

__all__ = ["Container"]

A = TypeVar("A", bound=Agent)


class _ContainerState(Enum):
    NEW = "new"
    OPEN = "open"
    CLOSING = "closing"
    CLOSED = "closed"


@final
class Container:
    """Hosts agents on one event loop; use it as an async context manager.

    ::

        async with Container(platform="demo") as container:
            await container.start(Buyer("buyer"))
            await container.wait()          # until every agent is deleted

    The container owns one task group (every agent's task runs in it) and
    one clock, which it hands to every agent. Leaving the ``async with``
    deletes every agent still live (each runs ``takedown``), then closes the
    transport if the container created it. A transport passed in belongs to
    the caller, who closes it; several containers may share one (e.g. one
    :class:`~agentrt.transport.InMemoryTransport` as a single platform).
    """

    def __init__(
        self,
        platform: str = "demo",
        *,
        transport: Transport | None = None,
        clock: Clock | None = None,
        name: str | None = None,
    ) -> None:
        """Create a container (started by ``async with``).

        Args:
            platform: the platform name in every hosted agent's AID.
            transport: how messages travel; ``None`` makes a private
                in-memory transport (agents of this container only).
            clock: the time source of every hosted agent (``None``: a new
                :class:`~agentrt.clock.RealClock`).
            name: the container's name in the white pages (default: random).
        """
        self._platform = platform
        self._owns_transport = transport is None
        self._transport: Transport = InMemoryTransport() if transport is None else transport
        self._clock: Clock = RealClock() if clock is None else clock
        self._name = name if name is not None else f"{platform}-{secrets.token_hex(3)}"
        self._agents: dict[str, Agent] = {}
        self._idle = asyncio.Event()
        self._idle.set()
        self._group: asyncio.TaskGroup | None = None
        self._state = _ContainerState.NEW

    @property
    def platform(self) -> str:
        """The platform name of the hosted agents."""
        return self._platform

    @property
    def name(self) -> str:
        """This container's name (as recorded in the white pages)."""
        return self._name

    @property
    def clock(self) -> Clock:
        """The clock every hosted agent uses."""
        return self._clock

    @property
    def transport(self) -> Transport:
        """The transport the hosted agents send through."""
        return self._transport

    @property
    def agents(self) -> Mapping[str, Agent]:
        """The live agents, by local name (a read-only view)."""
        return MappingProxyType(self._agents)

    async def __aenter__(self) -> Self:
        if self._state is not _ContainerState.NEW:
            raise AgentStateError("a container can be entered only once")
        group = asyncio.TaskGroup()
        await group.__aenter__()
        self._group = group
        self._state = _ContainerState.OPEN
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._state = _ContainerState.CLOSING
        group = self._group
        assert group is not None
        try:
            agents = list(self._agents.values())
            for agent in agents:
                agent._request_delete()
            for agent in agents:
                await agent.wait_deleted()
        finally:
            try:
                # Every agent task has ended, so the group has nothing to cancel; an
                # exception from the block propagates as itself, not in a group.
                await group.__aexit__(None, None, None)
            finally:
                self._group = None
                self._state = _ContainerState.CLOSED
                if self._owns_transport:
                    await self._transport.aclose()

    async def start(self, agent: A) -> A:
        """Start ``agent`` here and return it once its ``setup`` has returned.

        The agent is registered in the white pages (refused if its name is
        live anywhere on the platform), its inbox is opened, then ``setup``
        runs and its behaviours start.

        Raises:
            AgentStateError: when the container is not open or the agent was
                started before.
            AgentNameInUseError: when the name is taken.
            AgentSetupError: when ``setup`` raised (the agent is deleted).
        """
        if self._state is not _ContainerState.OPEN or self._group is None:
            raise AgentStateError(f"container {self._name} is not open")
        transport = self._transport
        agent._attach(transport, self._clock, self._platform, self._name, self._forget)
        aid = agent.aid
        try:
            await transport.ams.register(AMSEntry(aid, AgentState.ACTIVE, self._name))
        except BaseException:
            agent._detach()
            raise
        try:
            await transport.bind(aid, agent._mailbox.deliver)
        except BaseException:
            await transport.ams.deregister(aid)
            agent._detach()
            raise
        agent._state = AgentState.ACTIVE
        self._agents[aid.name] = agent
        self._idle.clear()
        ready: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        _supervisor.start_agent(self._group, agent, ready)
        await ready
        return agent

    def _forget(self, agent: Agent) -> None:
        if self._agents.get(agent.name) is agent:
            del self._agents[agent.name]
        if not self._agents:
            self._idle.set()

    async def wait(self) -> None:
        """Wait until every agent started here is deleted."""
        await self._idle.wait()
