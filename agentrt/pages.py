"""The white- and yellow-pages facades an agent uses (``agent.ams``, ``agent.df``)."""

from __future__ import annotations

from typing import TYPE_CHECKING, final

from agentrt.acl.aid import AID
from agentrt.state import AgentState
from agentrt.transport.directory import AMSEntry, AMSEvent, DFEntry, Service, wait_joined
from agentrt.transport.subscription import Subscription

if TYPE_CHECKING:
    from agentrt.agent import Agent

__all__ = ["AgentAMS", "AgentDF"]


@final
class AgentAMS:
    """The white pages as seen by one agent (``agent.ams``).

    Registration is the container's job (it happens in ``Container.start`` and
    is undone on deletion); agents search and subscribe.
    """

    def __init__(self, agent: Agent) -> None:
        self._agent = agent

    async def search(
        self,
        *,
        aid: AID | str | None = None,
        state: AgentState | None = None,
        container: str | None = None,
    ) -> list[AMSEntry]:
        """The live agents matching every criterion given.

        ``aid`` may be a bare name, which is looked up on the agent's platform.
        """
        agent = self._agent
        if isinstance(aid, str):
            aid = AID.parse(aid)
        if aid is not None and aid.platform is None and agent.aid.platform is not None:
            aid = aid.with_platform(agent.aid.platform)
        return await agent._require_transport().ams.search(
            aid=aid, state=state, container=container
        )

    async def subscribe(self) -> Subscription[AMSEvent]:
        """Join, leave and state-change events from now on; close it when done."""
        return await self._agent._require_transport().ams.subscribe()

    async def wait_joined(self, *names: str) -> None:
        """Wait until every agent named is live (those that start later too).

        Waits as long as it takes: bound it with ``asyncio.timeout``.
        """
        await wait_joined(self._agent._require_transport().ams, names)


@final
class AgentDF:
    """The yellow pages as seen by one agent (``agent.df``).

    >>> # await agent.df.register(Service(type="transport", name="truck",
    >>> #                                 properties={"size": "big"}))
    >>> # movers = await agent.df.search(type="transport", size="big")

    The agent's registrations are withdrawn when it is deleted.
    """

    def __init__(self, agent: Agent) -> None:
        self._agent = agent

    async def register(self, service: Service) -> DFEntry:
        """Offer ``service`` (replacing this agent's service of the same name)."""
        agent = self._agent
        return await agent._require_transport().df.register(agent.aid, service)

    async def deregister(self, service: Service | str | None = None) -> None:
        """Withdraw one service (by value or name), or all of this agent's services."""
        agent = self._agent
        name = service.name if isinstance(service, Service) else service
        await agent._require_transport().df.deregister(agent.aid, name)

    async def search(self, type: str | None = None, **properties: str) -> list[DFEntry]:
        """Entries whose service has ``type`` (when given) and every property given."""
        return await self._agent._require_transport().df.search(type, properties)

    async def subscribe(self, type: str | None = None, **properties: str) -> Subscription[DFEntry]:
        """New registrations matching ``type`` and ``properties``; close it when done."""
        return await self._agent._require_transport().df.subscribe(type, properties)
