"""White pages (AMS) and yellow pages (DF) spread over zenoh, with no central agent.

Each container answers for the agents it hosts, on the keys of
:mod:`agentrt.transport.zenoh_keys`:

* ``alive/<agent>``: a liveliness token while the agent is registered. zenoh
  removes it when the process dies (the socket closes), so a killed agent leaves
  every other container's view within milliseconds, or within the lease (10 s)
  when the network itself is cut.
* ``ams/<agent>``: a queryable answering with the agent's entry as JSON; a put on
  the same key announces a join or a state change to every ``ams/*`` subscriber.
* ``df/<agent>``: a queryable answering with the agent's services as JSON; a put
  on the same key announces the new set to every ``df/*`` subscriber.

Searches ask every container (``get ams/*``, ``get df/*``), so they see exactly
the agents whose processes answer now. Events come from a view each transport
keeps current from the announcements and the liveliness tokens.

Known limit: two containers registering the same name at the same instant can
both succeed (each checks the tokens before declaring its own).
"""

from __future__ import annotations

import asyncio
import json
import logging
import os
from collections.abc import Awaitable, Callable, Mapping
from typing import Final, final

from agentrt.acl.aid import AID
from agentrt.state import AgentState
from agentrt.transport._exceptions import AgentNameInUseError
from agentrt.transport.directory import (
    AMSEntry,
    AMSEvent,
    AMSEventKind,
    DFEntry,
    Service,
    select_entries,
)
from agentrt.transport.subscription import Subscription
from agentrt.transport.zenoh_link import HostedAgent, Presence, RawSample, ZenohLink

__all__ = [
    "DirectoryDecodeError",
    "ZenohWhitePages",
    "ZenohYellowPages",
    "decode_entry",
    "decode_services",
    "encode_entry",
    "encode_services",
]

_log = logging.getLogger(__name__)

DIRECTORY_VERSION: Final = 1
"""The ``"v"`` written in every AMS entry and DF registration payload."""

_EMPTY: Final[Mapping[str, str]] = {}

SETTLE_QUIET_S: Final = 0.05
"""A fresh session has settled when no liveliness token arrived for this long."""

SETTLE_MAX_S: Final = 0.5
"""The longest a fresh session waits to settle (when agents keep joining)."""


class DirectoryDecodeError(ValueError):
    """An AMS or DF payload from the network that is not what agentrt writes."""


# -- wire format ------------------------------------------------------------------
def encode_entry(entry: AMSEntry, pid: int | None = None) -> bytes:
    """An AMS entry as versioned JSON (with the hosting process id, for ``agentrt ps``)."""
    return json.dumps(
        {
            "v": DIRECTORY_VERSION,
            "aid": str(entry.aid),
            "state": entry.state.value,
            "container": entry.container,
            "pid": os.getpid() if pid is None else pid,
        }
    ).encode()


def decode_entry(payload: bytes) -> tuple[AMSEntry, int | None]:
    """The entry and process id in an AMS payload.

    Raises:
        DirectoryDecodeError: the payload is not a version-1 AMS entry; the message
            names the field.
    """
    data = _object(payload, "AMS entry")
    try:
        aid = AID.parse(_str(data, "aid"))
        state = AgentState(_str(data, "state"))
    except ValueError as error:
        raise DirectoryDecodeError(f"AMS entry: {error}") from None
    pid = data.get("pid")
    return AMSEntry(aid, state, _str(data, "container")), pid if isinstance(pid, int) else None


def encode_services(aid: AID, services: Mapping[str, Service]) -> bytes:
    """An agent's DF registrations as versioned JSON."""
    return json.dumps(
        {
            "v": DIRECTORY_VERSION,
            "aid": str(aid),
            "services": [
                {"type": s.type, "name": s.name, "properties": dict(s.properties)}
                for s in services.values()
            ],
        }
    ).encode()


def decode_services(payload: bytes) -> tuple[AID, tuple[Service, ...]]:
    """The provider and services in a DF payload.

    Raises:
        DirectoryDecodeError: the payload is not a version-1 DF registration.
    """
    data = _object(payload, "DF registration")
    services = data.get("services")
    if not isinstance(services, list):
        raise DirectoryDecodeError("DF registration: services: expected a list")
    result = []
    try:
        aid = AID.parse(_str(data, "aid"))
        for item in services:
            if not isinstance(item, dict):
                raise DirectoryDecodeError("DF registration: services[]: expected an object")
            properties = item.get("properties", {})
            if not isinstance(properties, dict) or not all(
                isinstance(k, str) and isinstance(v, str) for k, v in properties.items()
            ):
                raise DirectoryDecodeError(
                    "DF registration: properties: expected an object of strings"
                )
            result.append(Service(_str(item, "type"), _str(item, "name"), properties))
    except DirectoryDecodeError:
        raise
    except ValueError as error:
        raise DirectoryDecodeError(f"DF registration: {error}") from None
    return aid, tuple(result)


def _object(payload: bytes, what: str) -> dict[str, object]:
    try:
        data = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as error:
        raise DirectoryDecodeError(f"{what}: expected JSON: {error}") from None
    if not isinstance(data, dict):
        raise DirectoryDecodeError(f"{what}: expected a JSON object")
    if data.get("v") != DIRECTORY_VERSION:
        raise DirectoryDecodeError(
            f"{what}: v: expected {DIRECTORY_VERSION}, got {data.get('v')!r}"
        )
    return data


def _str(data: Mapping[str, object], key: str) -> str:
    value = data.get(key)
    if not isinstance(value, str):
        raise DirectoryDecodeError(f"{key}: expected a string, got {value!r}")
    return value


# -- white pages ------------------------------------------------------------------
GetLink = Callable[[str | None], Awaitable[ZenohLink]]
"""Returns the transport's open link, opening it for a platform on first use."""


@final
class ZenohWhitePages:
    """The AMS over zenoh (see the module docstring and ``WhitePages``).

    Owned by a :class:`~agentrt.transport.ZenohTransport`; the view (``_entries``,
    ``_live``) is updated only on the loop, by bridge handlers.
    """

    def __init__(self, get_link: GetLink) -> None:
        self._get_link = get_link
        self._hosted: dict[AID, tuple[HostedAgent, AMSEntry]] = {}
        self._entries: dict[str, AMSEntry] = {}
        self._live: set[str] = set()
        self._unseen: dict[str, AMSEntry] = {}
        self._subscribers: list[Subscription[AMSEvent]] = []
        self._leave_listeners: list[Callable[[str], None]] = []
        self._activity = asyncio.Event()
        self._changed = asyncio.Event()
        self._link: ZenohLink | None = None
        self._snapshot_taken = False
        self._settled = True  # False: the view may lack agents live before it started

    # views, fed by the transport once the link is open
    async def start(self, link: ZenohLink, *, settle: bool = True) -> None:
        """Start watching liveliness and announcements, and settle (when ``settle``).

        Settling: a peer that has just opened its session learns the existing
        declarations of the platform from its neighbours within a few
        milliseconds, and until then zenoh routes none of its queries or puts to
        them. The current liveliness tokens arrive as a burst of join events, so
        the start waits until :data:`SETTLE_QUIET_S` passes without one (at most
        :data:`SETTLE_MAX_S`). Clients route everything through their router and
        need no settling (``settle=False``); their view may then still lack agents
        that were live before it started, so :meth:`register` asks the router
        whether the name is live instead of trusting the view.
        """
        loop = asyncio.get_running_loop()
        self._link = link
        self._settled = settle
        link.watch_presence().set_handler(self._on_presence)
        link.subscribe(link.keys.all("ams")).set_handler(self._on_announce)
        if not settle:
            return
        deadline = loop.time() + SETTLE_MAX_S
        while (remaining := deadline - loop.time()) > 0:
            self._activity.clear()
            try:
                async with asyncio.timeout(min(SETTLE_QUIET_S, remaining)):
                    await self._activity.wait()
            except TimeoutError:
                break

    async def _snapshot(self) -> None:
        """Learn the entries of agents that joined before this view started.

        Done once, for the first event subscriber (LEFT events carry the last
        entry known): a process whose agents never subscribe never pays for it.
        """
        if self._snapshot_taken or self._link is None:
            return
        self._snapshot_taken = True
        for reply in await self._link.query(self._link.keys.all("ams")):
            entry = self._decode(reply)
            if entry is not None:
                self._entries.setdefault(entry.aid.name, entry)

    def on_leave(self, listener: Callable[[str], None]) -> None:
        """Call ``listener(name)`` on the loop each time an agent leaves the platform.

        Listeners run in the order added, after the LEFT event was published.
        """
        self._leave_listeners.append(listener)

    def is_live(self, name: str) -> bool:
        """Whether the view says ``name`` is live (may lag a fresh join)."""
        return name in self._live

    async def wait_live(self, names: set[str]) -> None:
        """Wait until every name in ``names`` is live in this view.

        Follows the liveliness tokens, which zenoh delivers to every session
        however late it joined; bound it with ``asyncio.timeout``.
        """
        await self._get_link(None)
        while not names <= self._live:
            self._changed.clear()
            await self._changed.wait()

    def hosted(self, aid: AID) -> HostedAgent | None:
        """The local declarations of ``aid`` if this container registered it."""
        held = self._hosted.get(aid)
        return None if held is None else held[0]

    def _on_presence(self, event: Presence) -> None:
        self._activity.set()
        self._changed.set()
        if event.joined:
            self._live.add(event.agent)
            waiting = self._unseen.pop(event.agent, None)
            if waiting is not None:
                self._publish(AMSEvent(AMSEventKind.JOINED, waiting))
            elif self._subscribers and event.agent not in self._entries and self._link is not None:
                # Its announcement may have gone out before this session could hear it.
                self._link.query_nowait(self._link.keys.ams(event.agent), self._on_announce)
            return
        self._live.discard(event.agent)
        self._unseen.pop(event.agent, None)
        entry = self._entries.pop(event.agent, None)
        if entry is None and self._link is not None:
            # Never announced to this view: all that is known is the name.
            entry = AMSEntry(AID(event.agent, self._link.keys.platform), AgentState.ACTIVE, "")
        if entry is not None:
            self._publish(AMSEvent(AMSEventKind.LEFT, entry))
        for listener in self._leave_listeners:
            listener(event.agent)

    def _on_announce(self, sample: RawSample) -> None:
        entry = self._decode(sample)
        if entry is None:
            return
        name = entry.aid.name
        previous = self._entries.get(name)
        self._entries[name] = entry
        if name not in self._live:
            # Announced before its token reached this view: JOINED waits for the
            # token, so a subscriber that sends on JOINED finds the agent live.
            self._unseen[name] = entry
        elif previous is None:
            self._publish(AMSEvent(AMSEventKind.JOINED, entry))
        elif previous != entry:
            self._publish(AMSEvent(AMSEventKind.STATE_CHANGED, entry))

    def _decode(self, sample: RawSample) -> AMSEntry | None:
        try:
            return decode_entry(sample.payload)[0]
        except DirectoryDecodeError as error:
            _log.warning("ignoring a bad AMS payload on %s: %s", sample.key, error)
            return None

    def _publish(self, event: AMSEvent) -> None:
        for subscription in self._subscribers:
            subscription.push(event)

    # the WhitePages protocol
    async def register(self, entry: AMSEntry) -> None:
        """Declare ``entry.aid`` live on the platform and announce it.

        Raises:
            AgentNameInUseError: a live agent, here or in another process, has the name.
        """
        link = await self._get_link(entry.aid.platform)
        if entry.aid in self._hosted:
            raise AgentNameInUseError(entry.aid, self._hosted[entry.aid][1].container)
        if self.is_live(entry.aid.name) or (
            not self._settled and await link.is_live(entry.aid.name)
        ):
            replies = await link.query(link.keys.ams(entry.aid.name), window_s=0.2)
            holder = next((e.container for r in replies if (e := self._decode(r))), None)
            raise AgentNameInUseError(entry.aid, holder)
        hosted = await link.host(entry.aid.name, lambda: encode_entry(entry))
        self._hosted[entry.aid] = (hosted, entry)
        link.put(link.keys.ams(entry.aid.name), encode_entry(entry))

    async def modify(self, entry: AMSEntry) -> None:
        """Change the entry of an agent registered here and announce it.

        Raises:
            KeyError: the agent is not registered by this container.
        """
        link = await self._get_link(entry.aid.platform)
        held = self._hosted.get(entry.aid)
        if held is None:
            raise KeyError(f"AMS: no agent {entry.aid} registered in this container")
        hosted, _ = held
        self._hosted[entry.aid] = (hosted, entry)
        hosted.describe = lambda: encode_entry(entry)
        link.put(link.keys.ams(entry.aid.name), encode_entry(entry))

    async def deregister(self, aid: AID) -> None:
        """Withdraw an agent registered here (its token, inbox and queryables)."""
        held = self._hosted.pop(aid, None)
        if held is None:
            return
        link = await self._get_link(aid.platform)
        link.unhost(aid.name)

    async def search(
        self,
        *,
        aid: AID | None = None,
        state: AgentState | None = None,
        container: str | None = None,
    ) -> list[AMSEntry]:
        """Ask every container for its live agents; keep those matching every criterion."""
        link = await self._get_link(None if aid is None else aid.platform)
        key = link.keys.all("ams") if aid is None else link.keys.ams(aid.name)
        entries = {e.aid: e for r in await link.query(key) if (e := self._decode(r))}
        return select_entries(entries.values(), aid=aid, state=state, container=container)

    async def subscribe(self) -> Subscription[AMSEvent]:
        """Joins, leaves and state changes seen from now on."""
        await self._get_link(None)
        await self._snapshot()
        subscription: Subscription[AMSEvent] = Subscription(
            on_close=lambda: self._subscribers.remove(subscription)
        )
        self._subscribers.append(subscription)
        return subscription

    def end_subscriptions(self) -> None:
        """Tell every subscriber the transport closed."""
        for subscription in self._subscribers:
            subscription.end()
        self._subscribers.clear()


# -- yellow pages -----------------------------------------------------------------
@final
class ZenohYellowPages:
    """The DF over zenoh (see the module docstring and ``YellowPages``).

    An agent's registrations live in the container that registered the agent in
    the AMS, and vanish with it. Invariant: ``_known`` mirrors the last
    announcement per agent and is cleared when the agent leaves, so a
    re-registration after a restart notifies subscribers again.
    """

    def __init__(self, get_link: GetLink, white: ZenohWhitePages) -> None:
        self._get_link = get_link
        self._white = white
        self._services: dict[AID, dict[str, Service]] = {}
        self._known: dict[str, frozenset[Service]] = {}
        self._subscribers: list[tuple[Subscription[DFEntry], str | None, Mapping[str, str]]] = []

    async def start(self, link: ZenohLink) -> None:
        """Start watching announcements (and leaves, through the white pages)."""
        link.subscribe(link.keys.all("df")).set_handler(self._on_announce)
        self._white.on_leave(self._forget)

    def _forget(self, name: str) -> None:
        self._known.pop(name, None)
        for aid in [a for a in self._services if a.name == name]:
            del self._services[aid]

    def _on_announce(self, sample: RawSample) -> None:
        try:
            aid, services = decode_services(sample.payload)
        except DirectoryDecodeError as error:
            _log.warning("ignoring a bad DF payload on %s: %s", sample.key, error)
            return
        before = self._known.get(aid.name, frozenset())
        self._known[aid.name] = frozenset(services)
        for service in services:
            if service in before:
                continue
            for subscription, type_, properties in self._subscribers:
                if service.matches(type_, properties):
                    subscription.push(DFEntry(aid, service))

    async def register(self, aid: AID, service: Service) -> DFEntry:
        """Record that ``aid`` offers ``service`` (replacing one of the same name).

        Raises:
            KeyError: ``aid`` is not registered in this container's white pages
                (registrations live with the agent's container).
        """
        await self._get_link(aid.platform)
        hosted = self._white.hosted(aid)
        if hosted is None:
            raise KeyError(f"DF: agent {aid} is not registered in this container's AMS")
        services = self._services.setdefault(aid, {})
        services[service.name] = service
        hosted.set_registrations(encode_services(aid, services))
        return DFEntry(aid, service)

    async def deregister(self, aid: AID, service_name: str | None = None) -> None:
        """Withdraw one service of ``aid`` (``None``: all); absent is fine."""
        services = self._services.get(aid)
        hosted = self._white.hosted(aid)
        if services is None or hosted is None:
            return
        if service_name is None:
            services.clear()
        else:
            services.pop(service_name, None)
        hosted.set_registrations(encode_services(aid, services))

    async def search(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> list[DFEntry]:
        """Ask every container; return the matching services of live agents."""
        link = await self._get_link(None)
        wanted = properties or _EMPTY
        found: list[DFEntry] = []
        for reply in await link.query(link.keys.all("df")):
            try:
                aid, services = decode_services(reply.payload)
            except DirectoryDecodeError as error:
                _log.warning("ignoring a bad DF reply from %s: %s", reply.key, error)
                continue
            found += [DFEntry(aid, s) for s in services if s.matches(type, wanted)]
        return sorted(found, key=lambda e: (str(e.aid), e.service.name))

    async def subscribe(
        self, type: str | None = None, properties: Mapping[str, str] | None = None
    ) -> Subscription[DFEntry]:
        """New registrations matching ``type`` and ``properties``, from now on."""
        await self._get_link(None)
        record: tuple[Subscription[DFEntry], str | None, Mapping[str, str]]
        subscription: Subscription[DFEntry] = Subscription(
            on_close=lambda: self._subscribers.remove(record)
        )
        record = (subscription, type, dict(properties or _EMPTY))
        self._subscribers.append(record)
        return subscription

    def end_subscriptions(self) -> None:
        """Tell every subscriber the transport closed."""
        for subscription, _, _ in self._subscribers:
            subscription.end()
        self._subscribers.clear()
