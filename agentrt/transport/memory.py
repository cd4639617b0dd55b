"""The in-memory transport: agents of one process, on one event loop.

Messages are immutable values, so they pass by reference with no encoding
(like JADE's same-container delivery). Use it in unit tests and single-process
programs; several containers may share one instance to form one platform.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.state import AgentState
from agentrt.transport._exceptions import AgentNameInUseError, TransportClosedError
from agentrt.transport.base import Deliver
from agentrt.transport.directory import (
    AMSEntry,
    AMSEvent,
    AMSEventKind,
    DFEntry,
    Service,
    select_entries,
)
from agentrt.transport.subscription import Subscription

__all__ = ["InMemoryTransport", "InMemoryWhitePages", "InMemoryYellowPages"]

_EMPTY: Mapping[str, str] = {}


class _Closable:
    def __init__(self) -> None:
        self._closed = False

    def _check_open(self) -> None:
        if self._closed:
            raise TransportClosedError("the transport is closed")


@final
class InMemoryWhitePages(_Closable):
    """White pages in a dictionary (see :class:`~agentrt.transport.WhitePages`)."""

    def __init__(self) -> None:
        super().__init__()
        self._entries: dict[AID, AMSEntry] = {}
        self._subscribers: list[Subscription[AMSEvent]] = []

    def _publish(self, event: AMSEvent) -> None:
        for sub in self._subscribers:
            sub.push(event)

    async def register(self, entry: AMSEntry) -> None:
        """Add a live agent; refuse an AID that is live already."""
        self._check_open()
        held = self._entries.get(entry.aid)
        if held is not None:
            raise AgentNameInUseError(entry.aid, held.container)
        self._entries[entry.aid] = entry
        self._publish(AMSEvent(AMSEventKind.JOINED, entry))

    async def modify(self, entry: AMSEntry) -> None:
        """Replace a registered agent's entry."""
        self._check_open()
        if entry.aid not in self._entries:
            raise KeyError(f"AMS: no live agent {entry.aid}")
        self._entries[entry.aid] = entry
        self._publish(AMSEvent(AMSEventKind.STATE_CHANGED, entry))

    async def deregister(self, aid: AID) -> None:
        """Remove an agent (absent is fine)."""
        self._check_open()
        entry = self._entries.pop(aid, None)
        if entry is not None:
            self._publish(AMSEvent(AMSEventKind.LEFT, entry))

    async def search(
        self,
        *,
        aid: AID | None = None,
        state: AgentState | None = None,
        container: str | None = None,
    ) -> list[AMSEntry]:
        """The live agents matching every criterion given."""
        self._check_open()
        return select_entries(self._entries.values(), aid=aid, state=state, container=container)

    async def subscribe(self) -> Subscription[AMSEvent]:
        """Join/leave/state events from now on."""
        self._check_open()
        sub: Subscription[AMSEvent] = Subscription(on_close=lambda: self._subscribers.remove(sub))
        self._subscribers.append(sub)
        return sub

    def is_live(self, aid: AID) -> bool:
        """Whether ``aid`` is registered (a cheap synchronous check)."""
        return aid in self._entries

    def close(self) -> None:
        """End every subscription; later calls raise ``TransportClosedError``."""
        self._closed = True
        for sub in self._subscribers:
            sub.end()
        self._subscribers.clear()


@final
class InMemoryYellowPages(_Closable):
    """Yellow pages in a dictionary (see :class:`~agentrt.transport.YellowPages`)."""

    def __init__(self) -> None:
        super().__init__()
        self._entries: dict[tuple[AID, str], DFEntry] = {}
        self._subscribers: list[tuple[str | None, Mapping[str, str], Subscription[DFEntry]]] = []

    async def register(self, aid: AID, service: Service) -> DFEntry:
        """Record (or replace, by service name) that ``aid`` offers ``service``."""
        self._check_open()
        entry = DFEntry(aid, service)
        self._entries[(aid, service.name)] = entry
        for type_, props, sub in self._subscribers:
            if service.matches(type_, props):
                sub.push(entry)
        return entry

    async def deregister(self, aid: AID, service_name: str | None = None) -> None:
        """Withdraw one service of ``aid``, or all of them."""
        self._check_open()
        if service_name is not None:
            self._entries.pop((aid, service_name), None)
            return
        for key in [k for k in self._entries if k[0] == aid]:
            del self._entries[key]

    async def search(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> list[DFEntry]:
        """Entries whose service matches ``type`` and ``properties``."""
        self._check_open()
        props = properties or _EMPTY
        found = [e for e in self._entries.values() if e.service.matches(type, props)]
        return sorted(found, key=lambda e: (str(e.aid), e.service.name))

    async def subscribe(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> Subscription[DFEntry]:
        """New matching registrations from now on."""
        self._check_open()
        record: tuple[str | None, Mapping[str, str], Subscription[DFEntry]]
        sub: Subscription[DFEntry] = Subscription(on_close=lambda: self._subscribers.remove(record))
        record = (type, dict(properties or _EMPTY), sub)
        self._subscribers.append(record)
        return sub

    def close(self) -> None:
        """End every subscription; later calls raise ``TransportClosedError``."""
        self._closed = True
        for _, _, sub in self._subscribers:
            sub.end()
        self._subscribers.clear()


@final
class InMemoryTransport:
    """A :class:`~agentrt.transport.Transport` within one process.

    ``send`` calls each receiver's ``deliver`` synchronously, before it returns,
    so per-pair order is the call order. An agent is "live" for delivery
    exactly when it has a bound inbox.
    """

    def __init__(self) -> None:
        self._inboxes: dict[AID, Deliver] = {}
        self._ams = InMemoryWhitePages()
        self._df = InMemoryYellowPages()
        self._closed = False

    @property
    def ams(self) -> InMemoryWhitePages:
        """The white pages."""
        return self._ams

    @property
    def df(self) -> InMemoryYellowPages:
        """The yellow pages."""
        return self._df

    async def bind(self, aid: AID, deliver: Deliver) -> None:
        """Open the inbox of ``aid``."""
        if self._closed:
            raise TransportClosedError("the transport is closed")
        if aid in self._inboxes:
            raise AgentNameInUseError(aid)
        self._inboxes[aid] = deliver

    async def unbind(self, aid: AID) -> None:
        """Close the inbox of ``aid`` (absent is fine)."""
        self._inboxes.pop(aid, None)

    async def send(self, msg: ACLMessage) -> tuple[AID, ...]:
        """Deliver ``msg`` to every receiver now; return those with no inbox."""
        if self._closed:
            raise TransportClosedError("the transport is closed")
        missing: tuple[AID, ...] = ()
        inboxes = self._inboxes
        for receiver in msg.receivers:
            deliver = inboxes.get(receiver)
            if deliver is None:
                missing += (receiver,)
            else:
                deliver(msg)
        return missing

    async def aclose(self) -> None:
        """Drop every inbox and end every subscription; idempotent."""
        if self._closed:
            return
        self._closed = True
        self._inboxes.clear()
        self._ams.close()
        self._df.close()
