"""The white pages (AMS) and yellow pages (DF): what a transport must provide.

The directory is part of the transport contract because it is distributed the
same way messages are: in one process an :class:`InMemoryTransport` keeps it in
dictionaries; across processes the zenoh transport spreads it over liveliness
tokens and queryables, with no central agent. Agents use the facades
``agent.ams`` and ``agent.df``; containers call these Protocols directly.

All methods are called on the event-loop thread; subscriptions are fed on it.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType
from typing import Protocol, final

from agentrt.acl.aid import AID
from agentrt.state import AgentState
from agentrt.transport.subscription import Subscription

__all__ = [
    "AMSEntry",
    "AMSEvent",
    "AMSEventKind",
    "DFEntry",
    "Service",
    "WhitePages",
    "YellowPages",
    "select_entries",
    "wait_joined",
]


@final
@dataclass(frozen=True, slots=True)
class AMSEntry:
    """One live agent as the white pages know it.

    Attributes:
        aid: the agent's identifier (unique among live agents).
        state: ``ACTIVE`` or ``SUSPENDED`` (see :class:`agentrt.AgentState`).
        container: the name of the container hosting it.
    """

    aid: AID
    state: AgentState
    container: str


def select_entries(
    entries: Iterable[AMSEntry],
    *,
    aid: AID | None = None,
    state: AgentState | None = None,
    container: str | None = None,
) -> list[AMSEntry]:
    """The entries matching every criterion given, sorted by AID: ``WhitePages.search``."""
    found = [
        e
        for e in entries
        if (aid is None or e.aid == aid)
        and (state is None or e.state is state)
        and (container is None or e.container == container)
    ]
    return sorted(found, key=lambda e: str(e.aid))


@final
class AMSEventKind(Enum):
    """What happened to an agent in the white pages."""

    JOINED = "joined"
    LEFT = "left"
    STATE_CHANGED = "state-changed"


@final
@dataclass(frozen=True, slots=True)
class AMSEvent:
    """A white-pages change: ``kind`` happened to ``entry`` (its new value; for
    ``LEFT``, the last value known)."""

    kind: AMSEventKind
    entry: AMSEntry


def _empty() -> Mapping[str, str]:
    return MappingProxyType({})


@final
@dataclass(frozen=True, slots=True)
class Service:
    """A service an agent offers, as registered in the yellow pages.

    Attributes:
        type: what kind of service it is (searched by equality), e.g. ``"transport"``.
        name: its name, unique among one agent's services.
        properties: free str-to-str attributes (searched by subset), read-only.
    """

    type: str
    name: str
    properties: Mapping[str, str] = field(default_factory=_empty)

    def __post_init__(self) -> None:
        if not self.type or not self.name:
            raise ValueError(f"Service: expected a non-empty type and name, got {self!r}")
        object.__setattr__(self, "properties", MappingProxyType(dict(self.properties)))

    def __hash__(self) -> int:
        return hash((self.type, self.name, frozenset(self.properties.items())))

    def matches(self, type: str | None, properties: Mapping[str, str]) -> bool:
        """Whether this service has ``type`` (when given) and every property given."""
        if type is not None and self.type != type:
            return False
        return all(self.properties.get(k) == v for k, v in properties.items())


@final
@dataclass(frozen=True, slots=True)
class DFEntry:
    """One registration in the yellow pages: ``aid`` offers ``service``."""

    aid: AID
    service: Service


class WhitePages(Protocol):
    """The agent management service (AMS): which agents are live, where, in what state.

    Invariant: at most one live entry per AID across the whole platform.
    Searches return entries sorted by ``str(aid)``.
    """

    async def register(self, entry: AMSEntry) -> None:
        """Add a live agent.

        Raises:
            AgentNameInUseError: when an agent with that AID is live already.
        """
        ...

    async def modify(self, entry: AMSEntry) -> None:
        """Replace the entry of a registered agent (its state changed).

        Raises:
            KeyError: when the agent is not registered.
        """
        ...

    async def deregister(self, aid: AID) -> None:
        """Remove an agent; nothing happens when it is not registered."""
        ...

    async def search(
        self,
        *,
        aid: AID | None = None,
        state: AgentState | None = None,
        container: str | None = None,
    ) -> list[AMSEntry]:
        """The live agents matching every criterion given (none given: all)."""
        ...

    async def subscribe(self) -> Subscription[AMSEvent]:
        """A stream of JOINED / LEFT / STATE_CHANGED events from now on.

        The caller owns the subscription and closes it.
        """
        ...


class YellowPages(Protocol):
    """The directory facilitator (DF): which agents offer which services.

    An agent may register many services; registering a service with the name
    of one the agent already has replaces it. Searches return entries sorted by
    ``(str(aid), service.name)``.
    """

    async def register(self, aid: AID, service: Service) -> DFEntry:
        """Record that ``aid`` offers ``service``; return the entry."""
        ...

    async def deregister(self, aid: AID, service_name: str | None = None) -> None:
        """Withdraw one service of ``aid`` (``None``: all of them); absent is fine."""
        ...

    async def search(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> list[DFEntry]:
        """Entries whose service has ``type`` (when given) and every property given."""
        ...

    async def subscribe(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> Subscription[DFEntry]:
        """A stream of new registrations matching ``type`` and ``properties``.

        The caller owns the subscription and closes it.
        """
        ...


async def wait_joined(pages: WhitePages, names: Iterable[str]) -> None:
    """Return once every agent in ``names`` is in ``pages``, already or by a JOINED event.

    It subscribes before it searches, so an agent that joins in between is not
    missed. It waits as long as it takes: bound it with ``asyncio.timeout``.
    """
    events = await pages.subscribe()
    try:
        pending = set(names) - {e.aid.name for e in await pages.search()}
        while pending:
            event = await events.receive()
            if event.kind is AMSEventKind.JOINED:
                pending.discard(event.entry.aid.name)
    finally:
        await events.aclose()
