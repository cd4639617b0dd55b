"""An agent's mailbox: routes incoming messages to behaviours by template.

Routing rule: each incoming message goes to every *routed* behaviour (one added
with a template) whose template matches it; a message that no template matches
is *kept* in the agent's shared queue, where behaviours added without a
template receive it (each kept message is received once), and where a routed
behaviour added later claims the messages its template matches.

Overflow policy (as in JADE): every queue is bounded by ``capacity``; a message
arriving at a full queue evicts the **oldest** message of that queue, which is
counted in :attr:`MailboxStats.dropped` and logged. Delivery never blocks the
transport.

While the agent is suspended messages are still queued, but no waiting
receiver is woken; resuming wakes them.

Receiving with a template (JADE's ``receive(MessageTemplate)``) takes the first
message of a queue that the template matches and leaves the others in order.
Such receivers wait as *watchers*: every arrival wakes them all, because a
message one of them cannot take may be the one another is waiting for (plain
receivers are woken one per message).
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import final

from agentrt.acl.message import ACLMessage
from agentrt.acl.template import MessageTemplate

__all__ = ["Mailbox", "MailboxStats"]


@final
@dataclass(frozen=True, slots=True)
class MailboxStats:
    """A snapshot of an agent's mailbox counters.

    Attributes:
        capacity: the bound of each queue (the shared one and each routed one).
        queued: messages waiting in all queues now.
        received: messages delivered to the agent in total.
        dropped: messages evicted because their queue was full.
    """

    capacity: int
    queued: int
    received: int
    dropped: int


@final
class Inbox:
    """One queue of the mailbox, with the receivers waiting on it."""

    __slots__ = ("items", "waiters", "watchers", "template")

    def __init__(self, template: MessageTemplate | None) -> None:
        self.items: deque[ACLMessage] = deque()
        self.waiters: deque[asyncio.Future[None]] = deque()
        self.watchers: list[asyncio.Future[None]] = []
        self.template = template


@final
class Mailbox:
    """The bounded, template-routed queues of one agent (see the module docstring).

    The transport calls :meth:`deliver` on the loop thread; behaviours take
    messages with :meth:`receive` / :meth:`receive_nowait` on their inbox.
    """

    def __init__(
        self,
        capacity: int,
        on_drop: Callable[[ACLMessage], None] | None = None,
        on_template_error: Callable[[MessageTemplate, Exception], None] | None = None,
    ) -> None:
        """Create an empty mailbox.

        Args:
            capacity: the bound of each queue (at least 1).
            on_drop: called with each evicted message (the agent logs it).
            on_template_error: called when a template's predicate raises; the
                template then counts as not matching, so a broken custom
                template never breaks the sender's ``send``.
        """
        if capacity < 1:
            raise ValueError(f"mailbox capacity: expected >= 1, got {capacity}")
        self._capacity = capacity
        self._routes: list[Inbox] = []
        self.kept = Inbox(None)
        self._suspended = False
        self._received = 0
        self._dropped = 0
        self._on_drop = on_drop
        self._on_template_error = on_template_error

    def deliver(self, msg: ACLMessage) -> None:
        """Route ``msg`` (the transport's ``deliver`` callback; never blocks)."""
        self._received += 1
        matched = False
        for inbox in self._routes:
            if self._matches(inbox, msg):
                self._put(inbox, msg)
                matched = True
        if not matched:
            self._put(self.kept, msg)

    def _matches(self, inbox: Inbox, msg: ACLMessage) -> bool:
        template = inbox.template
        assert template is not None
        try:
            return template.match(msg)
        except Exception as exc:
            if self._on_template_error is not None:
                self._on_template_error(template, exc)
            return False

    def _put(self, inbox: Inbox, msg: ACLMessage) -> None:
        items = inbox.items
        if len(items) >= self._capacity:
            evicted = items.popleft()
            self._dropped += 1
            if self._on_drop is not None:
                self._on_drop(evicted)
        items.append(msg)
        if not self._suspended:
            _wake_one(inbox)
            if inbox.watchers:
                _wake_all(inbox)

    def add_route(self, template: MessageTemplate) -> Inbox:
        """A new routed queue; it claims the kept messages ``template`` matches."""
        inbox = Inbox(template)
        self._routes.append(inbox)
        kept = self.kept.items
        if kept:
            matches = [self._matches(inbox, m) for m in kept]
            if any(matches):
                claimed = [m for m, hit in zip(kept, matches, strict=True) if hit]
                remaining = [m for m, hit in zip(kept, matches, strict=True) if not hit]
                kept.clear()
                kept.extend(remaining)
                inbox.items.extend(claimed)
        return inbox

    def remove_route(self, inbox: Inbox) -> None:
        """Drop a routed queue; its unread messages no other route takes are kept."""
        if inbox in self._routes:
            self._routes.remove(inbox)
            for msg in inbox.items:
                if not any(self._matches(r, msg) for r in self._routes):
                    self._put(self.kept, msg)
            inbox.items.clear()

    def suspend(self) -> None:
        """Keep queueing but wake nobody until :meth:`resume`."""
        self._suspended = True

    def resume(self) -> None:
        """Wake the receivers that have messages waiting."""
        self._suspended = False
        for inbox in (self.kept, *self._routes):
            for _ in range(len(inbox.items)):
                if not _wake_one(inbox):
                    break
            if inbox.items and inbox.watchers:
                _wake_all(inbox)

    def receive_nowait(self, inbox: Inbox) -> ACLMessage | None:
        """The next message of ``inbox``, or ``None``."""
        if inbox.items and not self._suspended:
            return inbox.items.popleft()
        return None

    def take_matching(self, inbox: Inbox, template: MessageTemplate) -> ACLMessage | None:
        """Remove and return the first message of ``inbox`` that ``template`` matches.

        ``None`` when none does, or while the agent is suspended. A template that
        raises counts as not matching (and is reported, as in routing).
        """
        if self._suspended:
            return None
        items = inbox.items
        for index, msg in enumerate(items):
            try:
                hit = template.match(msg)
            except Exception as exc:
                if self._on_template_error is not None:
                    self._on_template_error(template, exc)
                return None
            if hit:
                del items[index]
                return msg
        return None

    def add_watcher(self, inbox: Inbox) -> asyncio.Future[None]:
        """Register and return a future resolved at the next arrival in ``inbox``."""
        watcher: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        inbox.watchers.append(watcher)
        return watcher

    def discard_watcher(self, inbox: Inbox, waiter: asyncio.Future[None]) -> None:
        """Forget a watcher (it never holds a wake-up another receiver needs)."""
        if not waiter.done():
            waiter.cancel()
        try:
            inbox.watchers.remove(waiter)
        except ValueError:
            pass

    def add_waiter(self, inbox: Inbox) -> asyncio.Future[None]:
        """Register and return a future resolved when ``inbox`` gets a message."""
        waiter: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        inbox.waiters.append(waiter)
        return waiter

    def discard_waiter(self, inbox: Inbox, waiter: asyncio.Future[None]) -> None:
        """Forget ``waiter``; if it was woken for a message it will not take, pass it on."""
        if not waiter.done():
            waiter.cancel()
            try:
                inbox.waiters.remove(waiter)
            except ValueError:
                pass
        elif inbox.items and not self._suspended:
            _wake_one(inbox)

    def statistics(self) -> MailboxStats:
        """The current counters as a frozen snapshot."""
        queued = len(self.kept.items) + sum(len(r.items) for r in self._routes)
        return MailboxStats(self._capacity, queued, self._received, self._dropped)


def _wake_all(inbox: Inbox) -> None:
    watchers, inbox.watchers = inbox.watchers, []
    for watcher in watchers:
        if not watcher.done():
            watcher.set_result(None)


def _wake_one(inbox: Inbox) -> bool:
    waiters = inbox.waiters
    while waiters:
        waiter = waiters.popleft()
        if not waiter.done():
            waiter.set_result(None)
            return True
    return False
