# mypy: disallow-untyped-calls=False
# (zenoh-python 1.10's stubs leave undeclare()/close() and a few others unannotated.)
"""One process's zenoh session on one platform: declarations, puts and queries.

A :class:`ZenohLink` owns exactly one ``zenoh.Session`` and everything declared on
it (publishers, subscribers, queryables, liveliness tokens). It speaks bytes and
agent names only; ACL messages, AMS descriptions and DF registrations are encoded
by its users (:mod:`agentrt.transport.zenoh_transport`,
:mod:`agentrt.transport.zenoh_directory`). All zenoh callbacks go through
:class:`~agentrt.transport.zenoh_bridge.LoopBridge`; every method runs on the
loop that opened the link.

Lifecycle: :meth:`ZenohLink.open` -> ``OPEN`` -> :meth:`aclose` -> ``CLOSED``.
``aclose`` closes every bridge first (so no callback can block), then undeclares
everything and closes the session, on every exit path of the owner: a process
that exits with a callback subscriber still declared never exits (zenoh-python
1.10).
"""

from __future__ import annotations

import asyncio
import enum
import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final, Protocol, final

import zenoh

from agentrt.transport.zenoh_bridge import LoopBridge
from agentrt.transport.zenoh_config import ZenohSettings, open_session
from agentrt.transport.zenoh_keys import PlatformKeys, validate_name

__all__ = [
    "AgentAlreadyLiveError",
    "HostedAgent",
    "LinkClosedError",
    "LinkState",
    "Presence",
    "PresenceStream",
    "RawSample",
    "SampleStream",
    "ZenohLink",
]

_log = logging.getLogger(__name__)

INBOX_CAPACITY: Final = 4096
"""Unconsumed messages one agent's inbox holds before zenoh is back-pressured."""

CHANNEL_CAPACITY: Final = 65536
"""Samples zenoh's own channel holds per subscription, ahead of its bridge.

Generous on purpose: a put from the loop to a subscriber of the same session
is delivered on the loop's own thread, and it would wait for a full channel
that only that loop can empty. Memory is taken only as samples pile up.
"""

QUERY_WINDOW_S: Final = 1.0
"""How long a directory query waits for replies from every container."""


class LinkClosedError(Exception):
    """An operation on a :class:`ZenohLink` that was closed (by its owner)."""


class AgentAlreadyLiveError(Exception):
    """An agent name that is already live on the platform, in this or another process."""


class LinkState(enum.Enum):
    """Lifecycle of a link; checked on every operation."""

    OPEN = "open"
    CLOSED = "closed"


@final
@dataclass(frozen=True, slots=True)
class RawSample:
    """A sample as the loop sees it: its key, its bytes, and whether it was a delete."""

    key: str
    payload: bytes
    deleted: bool = False


@final
@dataclass(frozen=True, slots=True)
class Presence:
    """A liveliness change: ``agent`` became live (``joined``) or went away."""

    agent: str
    joined: bool


class _Undeclarable(Protocol):
    def undeclare(self) -> None: ...


@final
class SampleStream:
    """Samples of one subscription, in arrival order; ``aclose()`` undeclares it.

    ``get()`` waits for the next sample; ``get_nowait()`` never waits. Both raise
    :class:`~agentrt.transport.zenoh_bridge.BridgeClosedError` once closed and empty.
    """

    def __init__(self, bridge: LoopBridge[RawSample], on_close: Callable[[], None]) -> None:
        self._bridge = bridge
        self._on_close = on_close

    async def get(self) -> RawSample:
        """The next sample, waiting for it."""
        return await self._bridge.get()

    def get_nowait(self) -> RawSample | None:
        """The next sample if one is queued, else ``None``."""
        return self._bridge.get_nowait()

    def set_handler(self, handler: Callable[[RawSample], None]) -> None:
        """From now on, call ``handler`` on the loop for each sample (queued ones first).

        After this, ``get`` is not used: the handler consumes every sample.
        """
        self._bridge.set_handler(handler)

    def aclose_nowait(self) -> None:
        """Close the stream and undeclare its subscriber (idempotent)."""
        if not self._bridge.closed:
            self._bridge.close()
            self._on_close()

    async def aclose(self) -> None:
        """Close the stream and undeclare its subscriber (idempotent)."""
        self.aclose_nowait()


@final
class HostedAgent:
    """What a link declared for one agent it hosts: inbox, token, queryables.

    ``inbox`` yields the raw bytes put on ``inbox/<name>``. The AMS and DF
    queryables answer with ``describe()`` and the last :meth:`set_registrations`.
    """

    def __init__(
        self, link: ZenohLink, name: str, inbox: SampleStream, describe: Callable[[], bytes]
    ) -> None:
        self.name = name
        self.inbox = inbox
        self.describe = describe
        """Returns the AMS description; replace it when the description changes."""
        self.registrations: bytes = b""
        """The DF payload the queryable answers with (none while empty)."""
        self._link = link

    def set_registrations(self, payload: bytes) -> None:
        """Publish new DF registrations: answer queries with them and announce them."""
        self.registrations = payload
        self._link.put(self._link.keys.df(self.name), payload)


@final
class ZenohLink:
    """The zenoh session of one process on one platform (see the module docstring)."""

    def __init__(
        self,
        session: zenoh.Session,
        keys: PlatformKeys,
        loop: asyncio.AbstractEventLoop,
    ) -> None:
        """Wrap an open session; use :meth:`open` rather than calling this."""
        self.keys = keys
        self._session = session
        self._loop = loop
        self._state = LinkState.OPEN
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._declared: list[_Undeclarable] = []
        self._bridges: list[LoopBridge[RawSample]] = []
        self._query_bridges: list[LoopBridge[zenoh.Query]] = []
        self._hosted: dict[str, tuple[HostedAgent, list[_Undeclarable]]] = {}

    @classmethod
    async def open(cls, settings: ZenohSettings, platform: str) -> ZenohLink:
        """Open a session with ``settings`` and join ``platform``.

        Opening may wait up to zenoh's connect timeout, so it runs in a thread.

        Raises:
            zenoh.ZError: no ``connect`` endpoint could be reached (including a
                refused login, which zenoh reports as a timeout).
        """
        keys = PlatformKeys(platform)
        session = await asyncio.to_thread(open_session, settings)
        return cls(session, keys, asyncio.get_running_loop())

    @property
    def state(self) -> LinkState:
        """``OPEN`` until :meth:`aclose`."""
        return self._state

    @property
    def session_id(self) -> str:
        """This session's zenoh id, unique per process; names the container."""
        return str(self._session.zid())

    def _check_open(self) -> None:
        if self._state is not LinkState.OPEN:
            raise LinkClosedError("the zenoh link is closed")

    # -- publishing -------------------------------------------------------------
    def put(self, key: str, payload: bytes) -> None:
        """Put ``payload`` on ``key`` reliably (congestion control BLOCK).

        One publisher per key is declared on first use and kept until ``aclose``.
        """
        self._check_open()
        publisher = self._publishers.get(key)
        if publisher is None:
            publisher = self._session.declare_publisher(
                key, congestion_control=zenoh.CongestionControl.BLOCK
            )
            self._publishers[key] = publisher
        publisher.put(payload)

    def forget_publisher(self, key: str) -> None:
        """Undeclare the publisher :meth:`put` declared for ``key``, if any.

        For keys nobody will be sent to again (an agent that left), so the
        cache holds only live destinations; a later ``put`` declares it anew.
        """
        publisher = self._publishers.pop(key, None)
        if publisher is not None:
            publisher.undeclare()

    def publisher_keys(self) -> frozenset[str]:
        """The keys that have a declared publisher now."""
        return frozenset(self._publishers)

    # -- subscribing ------------------------------------------------------------
    def subscribe(self, key: str, capacity: int = INBOX_CAPACITY) -> SampleStream:
        """Subscribe to ``key`` (wildcards allowed) and stream its samples."""
        self._check_open()
        bridge: LoopBridge[RawSample] = LoopBridge(self._loop, capacity)
        subscriber = self._session.declare_subscriber(
            key, zenoh.handlers.FifoChannel(CHANNEL_CAPACITY)
        )
        bridge.feed(subscriber.handler, _raw, key)
        return self._stream(bridge, subscriber)

    def watch_presence(self) -> PresenceStream:
        """Stream agents joining and leaving the platform, current ones first."""
        self._check_open()
        bridge: LoopBridge[RawSample] = LoopBridge(self._loop, INBOX_CAPACITY)
        key = self.keys.all("alive")
        subscriber = self._session.liveliness().declare_subscriber(
            key, zenoh.handlers.FifoChannel(CHANNEL_CAPACITY), history=True
        )
        bridge.feed(subscriber.handler, _raw, key)
        return PresenceStream(self.keys, self._stream(bridge, subscriber))

    def _stream(self, bridge: LoopBridge[RawSample], declared: _Undeclarable) -> SampleStream:
        self._bridges.append(bridge)
        self._declared.append(declared)

        def on_close() -> None:
            if declared in self._declared:
                self._declared.remove(declared)
                self._bridges.remove(bridge)
                declared.undeclare()

        return SampleStream(bridge, on_close)

    # -- querying ---------------------------------------------------------------
    async def query(self, selector: str, window_s: float = QUERY_WINDOW_S) -> list[RawSample]:
        """Ask every queryable matching ``selector``; return their replies.

        Waits until every matching queryable answered or ``window_s`` seconds
        passed (zenoh's query timeout, not a cancellation deadline).
        Error replies are logged and left out.
        """
        self._check_open()
        return await self._collect(
            lambda handler: self._session.get(selector, handler, timeout=window_s)
        )

    def query_nowait(
        self,
        selector: str,
        on_reply: Callable[[RawSample], None],
        window_s: float = QUERY_WINDOW_S,
    ) -> None:
        """Ask every queryable matching ``selector``; call ``on_reply`` on the loop per reply.

        Returns at once (usable from a bridge handler); error replies are logged.
        """
        self._check_open()

        def on_item(reply: zenoh.Reply | None) -> None:
            if reply is None:
                bridge.close()
            elif reply.ok is not None:
                on_reply(_raw(reply.ok))
            elif reply.err is not None:
                _log.warning("query error reply: %s", reply.err.payload.to_string())

        bridge: LoopBridge[zenoh.Reply | None] = LoopBridge(self._loop, 1024, on_item)
        self._session.get(
            selector,
            zenoh.handlers.Callback(bridge.push, lambda: bridge.push(None)),
            timeout=window_s,
        )

    async def live_agents(self, window_s: float = QUERY_WINDOW_S) -> list[str]:
        """Names of the agents live on the platform now (liveliness snapshot)."""
        return await self._live(self.keys.all("alive"), window_s)

    async def is_live(self, agent: str, window_s: float = QUERY_WINDOW_S) -> bool:
        """Whether ``agent`` is live on the platform now."""
        return bool(await self._live(self.keys.alive(agent), window_s))

    async def _live(self, key: str, window_s: float) -> list[str]:
        self._check_open()
        replies = await self._collect(
            lambda handler: self._session.liveliness().get(key, handler, timeout=window_s)
        )
        return sorted({self.keys.agent_of(reply.key) for reply in replies})

    async def _collect(
        self, start: Callable[[zenoh.handlers.Callback[zenoh.Reply]], None]
    ) -> list[RawSample]:
        done: asyncio.Future[None] = self._loop.create_future()
        replies: list[RawSample] = []

        def on_reply(reply: zenoh.Reply | None) -> None:
            if reply is None:
                if not done.done():
                    done.set_result(None)
            elif reply.ok is not None:
                replies.append(_raw(reply.ok))
            elif reply.err is not None:
                _log.warning("query error reply: %s", reply.err.payload.to_string())

        bridge: LoopBridge[zenoh.Reply | None] = LoopBridge(self._loop, 1024, on_reply)
        start(zenoh.handlers.Callback(bridge.push, lambda: bridge.push(None)))
        try:
            await done
        finally:
            bridge.close()
        return replies

    # -- hosting agents ---------------------------------------------------------
    async def host(self, name: str, describe: Callable[[], bytes]) -> HostedAgent:
        """Declare ``name``'s inbox, liveliness token and AMS/DF queryables.

        The queryables answer with the current ``describe()`` and
        :attr:`HostedAgent.registrations`; an empty payload is no answer.

        Args:
            name: the agent's name; must be one key chunk.
            describe: returns the agent's AMS description at query time.

        Only this link's own agents are checked for a clash: whether the name is
        live elsewhere on the platform is the caller's question (the white pages
        answer it from their view, without a network round trip per agent).

        Raises:
            AgentAlreadyLiveError: this link already hosts an agent of that name.
            InvalidNameError: ``name`` is not a valid key chunk.
        """
        self._check_open()
        validate_name(name)
        if name in self._hosted:
            raise AgentAlreadyLiveError(
                f"agent {name!r} is already live on platform {self.keys.platform!r}"
            )
        inbox = self.subscribe(self.keys.inbox(name))
        agent = HostedAgent(self, name, inbox, describe)
        declared: list[_Undeclarable] = [
            self._queryable(self.keys.ams(name), lambda: agent.describe()),
            self._queryable(self.keys.df(name), lambda: agent.registrations),
            self._session.liveliness().declare_token(self.keys.alive(name)),
        ]
        self._hosted[name] = (agent, declared)
        return agent

    def unhost(self, name: str) -> None:
        """Undeclare everything :meth:`host` declared for ``name`` (idempotent)."""
        entry = self._hosted.pop(name, None)
        if entry is None or self._state is not LinkState.OPEN:
            return
        agent, declared = entry
        agent.inbox.aclose_nowait()
        for item in reversed(declared):
            item.undeclare()
        for key in (self.keys.outbox(name), self.keys.df(name)):
            publisher = self._publishers.pop(key, None)
            if publisher is not None:
                publisher.undeclare()

    def _queryable(self, key: str, answer: Callable[[], bytes]) -> _Undeclarable:
        def on_query(query: zenoh.Query) -> None:
            try:
                payload = answer()
                if payload:
                    query.reply(key, payload)
            finally:
                query.drop()

        bridge: LoopBridge[zenoh.Query] = LoopBridge(self._loop, 256, on_query)
        self._query_bridges.append(bridge)
        return self._session.declare_queryable(key, bridge.push)

    # -- closing ----------------------------------------------------------------
    async def aclose(self) -> None:
        """Undeclare everything and close the session (idempotent, never raises)."""
        self.close()

    def close(self) -> None:
        """Synchronous :meth:`aclose`, for ``finally`` blocks and signal paths."""
        if self._state is LinkState.CLOSED:
            return
        self._state = LinkState.CLOSED
        for bridge in self._bridges:
            bridge.close()
        for query_bridge in self._query_bridges:
            query_bridge.close()
        try:
            for name in list(self._hosted):
                _, declared = self._hosted.pop(name)
                for item in reversed(declared):
                    item.undeclare()
            for item in reversed(self._declared):
                item.undeclare()
            for publisher in self._publishers.values():
                publisher.undeclare()
        except Exception:
            _log.exception("undeclaring zenoh entities failed; closing the session anyway")
        finally:
            self._declared.clear()
            self._publishers.clear()
            self._session.close()


@final
class PresenceStream:
    """Join/leave events of the platform's agents; ``aclose()`` undeclares it."""

    def __init__(self, keys: PlatformKeys, stream: SampleStream) -> None:
        self._keys = keys
        self._stream = stream

    async def get(self) -> Presence:
        """The next join or leave, waiting for it."""
        sample = await self._stream.get()
        return Presence(self._keys.agent_of(sample.key), joined=not sample.deleted)

    def set_handler(self, handler: Callable[[Presence], None]) -> None:
        """From now on, call ``handler`` on the loop for each event (queued ones first)."""
        keys = self._keys
        self._stream.set_handler(
            lambda sample: handler(Presence(keys.agent_of(sample.key), joined=not sample.deleted))
        )

    async def aclose(self) -> None:
        """Stop watching (idempotent)."""
        await self._stream.aclose()


_DELETE: Final = zenoh.SampleKind.DELETE


def _raw(sample: zenoh.Sample) -> RawSample:
    # Runs on a bridge's feeding thread, holding the GIL: keep it short.
    return RawSample(str(sample.key_expr), sample.payload.to_bytes(), sample.kind == _DELETE)
