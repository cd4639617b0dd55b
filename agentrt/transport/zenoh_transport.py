"""The zenoh transport: ACL messages between containers in different processes.

:class:`ZenohTransport` implements the core's ``Transport`` Protocol, so a
container uses it unchanged::

    transport = ZenohTransport(connect=["tcp/127.0.0.1:7447"], mode="peer")
    container = Container(platform="demo", transport=transport)

Messages travel as the core's versioned JSON codec on ``inbox/<receiver>``
(:mod:`agentrt.transport.zenoh_keys`); a container subscribes to its own agents'
inboxes only. With ``radio=True`` every send goes once to ``outbox/<sender>``
instead, and the world process relays it to the inboxes of receivers in comm
range. Bytes on an inbox that do not decode are logged with the key and the
reason, counted in :meth:`ZenohTransport.statistics`, and dropped; the messages
around them are delivered.

The session opens on first use (or :meth:`ZenohTransport.open`) for one platform:
the ``platform`` given, else that of the first agent registered or bound.
Whoever constructs the transport closes it (``aclose``), on every exit path.
"""

from __future__ import annotations

import asyncio
import enum
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final, final

from agentrt.acl import codec
from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.transport._exceptions import AgentNameInUseError, TransportClosedError
from agentrt.transport.base import Deliver
from agentrt.transport.zenoh_config import Mode, ZenohSettings
from agentrt.transport.zenoh_directory import ZenohWhitePages, ZenohYellowPages
from agentrt.transport.zenoh_link import LinkState, RawSample, SampleStream, ZenohLink

__all__ = ["TransportState", "ZenohTransport", "ZenohTransportStats"]

_log = logging.getLogger(__name__)

LIVENESS_WINDOW_S: Final = 2.0
"""The longest ``send`` asks the platform about a receiver its view does not have.

A cap, not a wait: the query ends when every session (or the router) has
answered, so it is a round trip when nothing is slow. Generous, because a
receiver wrongly found missing loses the message.
"""


@final
class TransportState(enum.Enum):
    """Lifecycle of a :class:`ZenohTransport`."""

    NEW = "new"
    OPEN = "open"
    CLOSED = "closed"


@final
@dataclass(frozen=True, slots=True)
class ZenohTransportStats:
    """Counters of one transport.

    Attributes:
        sent: messages put on the network (one per receiver; one per message in
            radio mode).
        delivered: messages decoded and handed to an inbox.
        undecodable: payloads on an inbox that were not a valid ACL message.
        undeliverable: receivers refused because no live agent had the name.
    """

    sent: int
    delivered: int
    undecodable: int
    undeliverable: int


@final
class ZenohTransport:
    """ACL messages and the platform directory over Eclipse Zenoh (see module docstring).

    Invariants: one zenoh session per transport; every method runs on the loop
    that first used it; after ``aclose`` every method raises
    :class:`~agentrt.transport.TransportClosedError`.
    """

    def __init__(
        self,
        *,
        connect: Sequence[str] = (),
        listen: Sequence[str] = (),
        mode: Mode = "peer",
        multicast_scouting: bool = False,
        user: str | None = None,
        password: str | None = None,
        config_file: Path | None = None,
        platform: str | None = None,
        radio: bool = False,
        settings: ZenohSettings | None = None,
    ) -> None:
        """Describe the session; nothing is opened until first use.

        Args:
            connect: endpoints of peers or routers, e.g. ``tcp/127.0.0.1:7447``.
            listen: endpoints to listen on.
            mode: ``peer`` or ``client`` (``router`` for a session that routes).
            multicast_scouting: discover peers by multicast (off by default).
            user: usrpwd user name for a router with authentication.
            password: usrpwd password.
            config_file: a zenoh JSON5 config applied first.
            platform: the platform to join (default: the first agent's).
            radio: publish every message on the sender's outbox for a world to
                relay, instead of on the receivers' inboxes.
            settings: complete settings, instead of the arguments above.
        """
        self._settings = settings or ZenohSettings.from_options(
            mode=mode,
            listen=listen,
            connect=connect,
            multicast_scouting=multicast_scouting,
            user=user,
            password=password,
            config_file=config_file,
        )
        self._platform = platform
        self._radio = radio
        self._state = TransportState.NEW
        self._link: ZenohLink | None = None
        self._opening = asyncio.Lock()
        self._ams = ZenohWhitePages(self._get_link)
        self._df = ZenohYellowPages(self._get_link, self._ams)
        self._inboxes: dict[AID, SampleStream] = {}
        self._key_cache: dict[tuple[str, str], str] = {}
        self._ams.on_leave(self._forget_destination)
        self._sent = 0
        self._delivered = 0
        self._undecodable = 0
        self._undeliverable = 0

    @property
    def ams(self) -> ZenohWhitePages:
        """The white pages of the platform (live agents, from every process)."""
        return self._ams

    @property
    def df(self) -> ZenohYellowPages:
        """The yellow pages of the platform (services of live agents)."""
        return self._df

    @property
    def state(self) -> TransportState:
        """``NEW`` until first use, ``OPEN``, then ``CLOSED`` after ``aclose``."""
        return self._state

    @property
    def radio(self) -> bool:
        """Whether sends go to the sender's outbox for a world to relay."""
        return self._radio

    async def open(self, platform: str | None = None) -> None:
        """Open the session now (instead of on first use) for ``platform``."""
        await self._get_link(platform)

    async def _get_link(self, platform: str | None) -> ZenohLink:
        if self._state is TransportState.CLOSED:
            raise TransportClosedError("the zenoh transport is closed")
        if self._link is not None:
            if platform is not None and platform != self._link.keys.platform:
                raise ValueError(
                    f"this transport serves platform {self._link.keys.platform!r}, not {platform!r}"
                )
            return self._link
        async with self._opening:
            if self._link is None:
                chosen = self._platform or platform
                if chosen is None:
                    raise ValueError(
                        "ZenohTransport: no platform given and no agent to take it from"
                    )
                link = await ZenohLink.open(self._settings, chosen)
                if self._is_closed():  # aclose() ran while the session was opening
                    link.close()
                    raise TransportClosedError("the zenoh transport is closed")
                try:
                    await self._ams.start(link, settle=self._settings.mode != "client")
                    await self._df.start(link)
                except BaseException:
                    link.close()
                    raise
                self._link = link
                self._state = TransportState.OPEN
        return await self._get_link(platform)

    def _is_closed(self) -> bool:
        return self._state is TransportState.CLOSED

    async def bind(self, aid: AID, deliver: Deliver) -> None:
        """Deliver messages on ``aid``'s inbox to ``deliver`` (on the loop).

        Messages that arrived between the AMS registration and this call are
        delivered first.

        Raises:
            AgentNameInUseError: ``aid`` is already bound here.
        """
        link = await self._get_link(aid.platform)
        if aid in self._inboxes:
            raise AgentNameInUseError(aid, "this container")
        hosted = self._ams.hosted(aid)
        inbox = hosted.inbox if hosted is not None else link.subscribe(link.keys.inbox(aid.name))
        self._inboxes[aid] = inbox
        inbox.set_handler(lambda sample: self._on_inbox(sample, deliver))

    def _on_inbox(self, sample: RawSample, deliver: Deliver) -> None:
        try:
            message = codec.loads(sample.payload)
        except ACLDecodeError as error:
            self._undecodable += 1
            _log.warning("dropping an undecodable message on %s: %s", sample.key, error)
            return
        self._delivered += 1
        deliver(message)

    async def unbind(self, aid: AID) -> None:
        """Stop delivering ``aid``'s messages (the AMS deregistration withdraws the rest)."""
        inbox = self._inboxes.pop(aid, None)
        if inbox is not None and self._ams.hosted(aid) is None:
            await inbox.aclose()

    async def send(self, msg: ACLMessage) -> tuple[AID, ...]:
        """Put ``msg`` on each receiver's inbox (or once on the sender's outbox in radio mode).

        A receiver counts as live when this transport's view of the AMS has it,
        or else when a liveliness query finds its token (it joined so recently
        that the view has not heard yet). The answer to that query comes from the
        receiver's session after its inbox declaration, so the put that follows
        is routed to it.

        Returns:
            The receivers with no live agent on their platform; nothing is sent to them.
        """
        sender = msg.sender
        if sender is None:
            raise ValueError("ZenohTransport.send: the message has no sender")
        link = self._link if self._state is TransportState.OPEN else None
        if link is None:
            link = await self._get_link(None)
        platform = link.keys.platform
        view = self._ams
        live: list[str] = []
        missing: list[AID] = []
        for receiver in msg.receivers:
            if receiver.platform not in (None, platform):
                missing.append(receiver)  # one transport reaches one platform
            elif view.is_live(receiver.name) or await link.is_live(
                receiver.name, window_s=LIVENESS_WINDOW_S
            ):
                live.append(receiver.name)
            else:
                missing.append(receiver)
        if live:
            payload = codec.dumps(msg)
            if self._radio:
                link.put(self._key("outbox", sender.name), payload)
                self._sent += 1
            else:
                for name in live:
                    link.put(self._key("inbox", name), payload)
                self._sent += len(live)
        self._undeliverable += len(missing)
        return tuple(missing)

    def _key(self, kind: str, name: str) -> str:
        """The (validated, cached) ``inbox``/``outbox`` key of ``name`` on this platform."""
        key = self._key_cache.get((kind, name))
        if key is None:
            assert self._link is not None
            keys = self._link.keys
            key = keys.inbox(name) if kind == "inbox" else keys.outbox(name)
            self._key_cache[(kind, name)] = key
        return key

    def _forget_destination(self, name: str) -> None:
        """``name`` left the platform: drop its cached keys and undeclare their publishers.

        Keeps the publisher cache bounded by the live agents this transport sends
        to, however many come and go; a later send to a rejoined ``name``
        declares a fresh publisher.
        """
        link = self._link
        for kind in ("inbox", "outbox"):
            key = self._key_cache.pop((kind, name), None)
            if key is not None and link is not None and link.state is LinkState.OPEN:
                link.forget_publisher(key)

    def publisher_keys(self) -> frozenset[str]:
        """The keys this transport's session has a declared publisher for (inboxes, pages)."""
        link = self._link
        return link.publisher_keys() if link is not None else frozenset()

    def statistics(self) -> ZenohTransportStats:
        """A snapshot of the counters."""
        return ZenohTransportStats(
            self._sent, self._delivered, self._undecodable, self._undeliverable
        )

    async def aclose(self) -> None:
        """End subscriptions, undeclare everything, close the session; idempotent."""
        self.close()

    def close(self) -> None:
        """Synchronous :meth:`aclose`, for ``finally`` blocks and signal handlers."""
        if self._state is TransportState.CLOSED:
            return
        self._state = TransportState.CLOSED
        self._ams.end_subscriptions()
        self._df.end_subscriptions()
        if self._link is not None:
            self._link.close()
