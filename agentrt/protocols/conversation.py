"""What every protocol shares: one conversation, its expected replies, its deadlines.

An :class:`Initiator` runs one conversation as a one-shot behaviour routed by
its ``conversation_id``, so one agent can run any number of conversations of
the same protocol at once. Each message it sends carries a fresh
``reply_with`` token; a reply is taken only from a responder it is waiting on,
with that token in ``in_reply_to`` and a performative the protocol allows at
that step. Everything else is sorted, never crashed on:

* a reply whose step timed out is **late**: ignored, recorded, and passed to
  :meth:`Initiator.on_late`;
* anything else (unknown sender or token, out-of-sequence performative) is
  **unexpected**: answered ``NOT_UNDERSTOOD``, recorded, and passed to
  :meth:`Initiator.on_unexpected`.

A :class:`Responder` is a cyclic behaviour routed by protocol and by the
performatives initiators send, which answers each conversation through hooks
that users override or replace with callbacks.
"""

from __future__ import annotations

import heapq
import itertools
import math
import re
import secrets
from collections import Counter
from collections.abc import Collection, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Generic, Self, TypeVar, final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.acl.template import MessageTemplate
from agentrt.behaviours.simple import CyclicBehaviour, OneShotBehaviour
from agentrt.protocols._exceptions import ConversationFailedError, ProtocolError
from agentrt.protocols.timebase import TimeBase

if TYPE_CHECKING:
    from datetime import datetime

    from agentrt.agent import Agent

__all__ = ["Initiator", "Responder"]

R = TypeVar("R")

_UNDELIVERED = re.compile(r"MTS-error \(agent-identifier :name ([^\s()]+)\)")


@final
@dataclass(frozen=True, slots=True)
class _Expectation:
    """A reply the initiator waits for from one responder."""

    step: str
    allowed: frozenset[Performative]
    deadline: float  # on the container clock; math.inf: until cancelled


Key = tuple[AID, str]  # (responder, the token its reply carries in in_reply_to)


@final
class _Awaited:
    """The replies an initiator waits for, by key, with per-step counts and a deadline heap.

    Every operation is O(1) or O(log n), so a conversation with n responders
    costs O(n log n), not O(n^2). Heap entries whose key was answered or
    re-expected with another deadline are stale and skipped lazily; endless
    expectations (``math.inf``) never enter the heap.
    """

    __slots__ = ("_by_key", "_steps", "_heap", "_seq")

    def __init__(self) -> None:
        self._by_key: dict[Key, _Expectation] = {}
        self._steps: Counter[str] = Counter()
        self._heap: list[tuple[float, int, Key]] = []
        self._seq = itertools.count()

    def __bool__(self) -> bool:
        return bool(self._by_key)

    def get(self, key: Key) -> _Expectation | None:
        return self._by_key.get(key)

    def add(self, key: Key, expectation: _Expectation) -> None:
        self.pop(key)
        self._by_key[key] = expectation
        self._steps[expectation.step] += 1
        if expectation.deadline != math.inf:
            heapq.heappush(self._heap, (expectation.deadline, next(self._seq), key))

    def pop(self, key: Key) -> _Expectation | None:
        expectation = self._by_key.pop(key, None)
        if expectation is not None:
            self._steps[expectation.step] -= 1
        return expectation

    def count(self, step: str) -> int:
        return self._steps[step]

    def keys(self, step: str) -> tuple[Key, ...]:
        return tuple(k for k, e in self._by_key.items() if e.step == step)

    def next_deadline(self) -> float:
        heap = self._heap
        while heap:
            deadline, _, key = heap[0]
            live = self._by_key.get(key)
            if live is not None and live.deadline == deadline:
                return deadline
            heapq.heappop(heap)
        return math.inf

    def pop_due(self, now: float) -> list[tuple[Key, _Expectation]]:
        """Remove and return the expectations due at ``now``, earliest (then oldest) first."""
        due: list[tuple[Key, _Expectation]] = []
        heap = self._heap
        while heap and heap[0][0] <= now:
            deadline, _, key = heapq.heappop(heap)
            live = self._by_key.get(key)
            if live is not None and live.deadline == deadline:
                self.pop(key)
                due.append((key, live))
        return due


class Initiator(OneShotBehaviour, Generic[R]):
    """The base of every protocol initiator: one conversation, awaited as a value.

    Start one with :meth:`start` (which adds it routed by its conversation)
    and ``await`` :meth:`result`. Override the hooks for JADE-style step
    callbacks; each runs on the behaviour's task, in the order messages and
    deadlines happen. JADE's ``handleAgree`` / ``handleInform`` /
    ``handleRefuse`` / ... are :meth:`on_reply` (match ``msg.performative``),
    ``handleAllResponses`` is :meth:`ContractNetInitiator.decide`,
    ``handleOutOfSequence`` is :meth:`on_unexpected`, and the timeouts JADE
    reports as missing responses arrive in :meth:`on_timeout`.

    A reply that misses its deadline can only be seen while the conversation
    still listens: during a later step (a Contract Net awaiting its winners),
    or during ``linger`` seconds after the last step when some responder
    timed out. Later than that it reaches the agent's unrouted messages.

    An agent may be among its own receivers (and answer through its own
    responder): the initiator skips the copies of what it sent itself and
    never answers itself NOT_UNDERSTOOD. A ``conversation_id`` given by the
    caller must be unique among the agent's live conversations.

    Invariants: the conversation ends when no reply is awaited any more (plus
    ``linger`` when a responder timed out), and every awaited reply has a
    deadline on the container's clock (only a running subscription waits
    until cancelled), so no conversation waits forever. The result is built
    once, when the conversation ends.
    """

    _sends: ClassVar[frozenset[Performative]] = frozenset()
    """The acts this initiator sends (their copies to itself are skipped)."""

    def __init__(
        self,
        *,
        protocol: str,
        conversation_id: str | None,
        time_base: TimeBase | None,
        linger: float,
        name: str | None,
    ) -> None:
        """Set up the conversation (subclasses pass their protocol's name)."""
        if linger < 0:
            raise ProtocolError(f"linger: expected seconds >= 0, got {linger}")
        super().__init__(name=name)
        self.linger = linger
        self.protocol = protocol
        self.conversation_id = (
            conversation_id if conversation_id is not None else f"{protocol}-{secrets.token_hex(8)}"
        )
        self._route = MessageTemplate(conversation_id=self.conversation_id)
        self._given_time_base = time_base
        self._time_base: TimeBase | None = None
        self._expected = _Awaited()
        self._closed: set[Key] = set()
        self._timed_out: list[AID] = []
        self._late: list[ACLMessage] = []
        self._unexpected: list[ACLMessage] = []
        self._tokens = itertools.count(1)
        self._outcome: tuple[R] | None = None  # set once, when the conversation ends

    # ------------------------------------------------------------ public API

    @property
    def route(self) -> MessageTemplate:
        """The template this initiator must be added with (its conversation)."""
        return self._route

    def start(self, agent: Agent) -> Self:
        """Add this initiator to ``agent``, routed by its conversation; return it."""
        agent.add_behaviour(self, self._route)
        return self

    async def result(self) -> R:
        """Wait for the conversation to end and return its result.

        Raises:
            ProtocolError: when it was never added to an agent (it would never end).
            ConversationFailedError: when it ended without one (a hook raised,
                it was killed, or the agent was deleted).
        """
        if self._agent is None:
            raise ProtocolError(
                f"conversation {self.conversation_id} was never started: call start(agent)"
            )
        await self.wait_ended()
        if self._outcome is None:
            error = ConversationFailedError(
                f"{self.protocol} conversation {self.conversation_id} ended without a result"
            )
            raise error from self.error
        return self._outcome[0]

    @property
    def time_base(self) -> TimeBase:
        """How this conversation maps its clock to ``reply_by`` (fixed when it starts).

        Raises:
            ProtocolError: before the conversation has started.
        """
        if self._time_base is None:
            raise ProtocolError(f"conversation {self.conversation_id} has not started")
        return self._time_base

    # ----------------------------------------------------------------- hooks

    async def on_reply(self, msg: ACLMessage) -> None:
        """Called after each in-sequence reply has been taken into the result."""

    async def on_timeout(self, responders: tuple[AID, ...]) -> None:
        """Called when ``responders`` did not answer a step by its deadline."""

    async def on_late(self, msg: ACLMessage) -> None:
        """Called with a reply that came after its step's deadline (it is ignored)."""

    async def on_unexpected(self, msg: ACLMessage) -> None:
        """Called with a message that fits no awaited reply (it got NOT_UNDERSTOOD)."""

    # ------------------------------------------------------- protocol side

    async def _open(self) -> None:
        """Send the first message(s) and expect the first replies."""
        raise NotImplementedError

    async def _take(self, step: str, responder: AID, msg: ACLMessage) -> None:
        """Take an in-sequence reply (or the platform's undeliverable FAILURE)."""
        raise NotImplementedError

    async def _progress(self) -> None:
        """Called after every event; moves the conversation to its next step."""

    def _missed(self, step: str, responders: tuple[AID, ...]) -> None:
        """Record that ``responders`` missed the deadline of ``step`` (before ``on_timeout``)."""

    def _build_result(self) -> R:
        raise NotImplementedError

    # ------------------------------------------------------------- engine

    async def run(self) -> None:
        """Drive the conversation to its end (the runtime calls this once)."""
        if self.template is not self._route:
            raise ProtocolError(
                f"{type(self).__name__} must be routed by its conversation: use "
                "initiator.start(agent) or agent.add_behaviour(initiator, initiator.route)"
            )
        clock = self.clock
        self._time_base = self._given_time_base or TimeBase.sample(clock)
        await self._open()
        await self._progress()
        while self._expected:
            deadline = self._expected.next_deadline()
            timeout = None if deadline == math.inf else max(0.0, deadline - clock.now())
            msg = await self.receive(timeout)
            if msg is None:
                await self._expire_due()
            else:
                await self._dispatch(msg)
            await self._progress()
        if self._timed_out and self.linger > 0:
            await self._listen_for_late(clock.now() + self.linger)
        self._outcome = (self._build_result(),)

    async def _listen_for_late(self, until: float) -> None:
        """After the last step: take late replies (and strays) until ``until``."""
        clock = self.clock
        while (now := clock.now()) < until:
            msg = await self.receive(until - now)
            if msg is None:
                return
            await self._dispatch(msg)

    def _token(self) -> str:
        return f"{self.conversation_id}.{next(self._tokens)}"

    def _deadline(self, reply_by: datetime | None, timeout: float | None) -> float:
        """The clock deadline of a step: ``reply_by`` when given, else now + ``timeout``."""
        if reply_by is not None:
            return self.time_base.to_clock(reply_by)
        if timeout is None:
            raise ProtocolError(f"conversation {self.conversation_id}: no reply_by and no timeout")
        return self.clock.now() + timeout

    def _qualified(self, receivers: Iterable[AID]) -> tuple[AID, ...]:
        platform = self.agent.aid.platform or ""
        return tuple(r.with_platform(platform) for r in receivers)

    def _expect(
        self,
        responders: Iterable[AID],
        token: str,
        step: str,
        allowed: Collection[Performative],
        deadline: float,
    ) -> None:
        expectation = _Expectation(step, frozenset(allowed), deadline)
        for responder in self._qualified(responders):
            self._expected.add((responder, token), expectation)

    def _awaiting(self, step: str) -> int:
        """How many replies are still awaited at ``step``."""
        return self._expected.count(step)

    def _awaited_keys(self, step: str) -> tuple[Key, ...]:
        """The (responder, token) pairs still awaited at ``step``."""
        return self._expected.keys(step)

    def _close(self, key: Key) -> None:
        """Stop awaiting ``key``; a reply to it from now on is late."""
        self._expected.pop(key)
        self._closed.add(key)

    async def _expire_due(self) -> None:
        due = self._expected.pop_due(self.clock.now())
        if not due:
            return
        by_step: dict[str, list[AID]] = {}
        for key, expectation in due:
            self._closed.add(key)
            by_step.setdefault(expectation.step, []).append(key[0])
        responders = tuple(dict.fromkeys(key[0] for key, _ in due))
        self._timed_out.extend(r for r in responders if r not in self._timed_out)
        self.agent.log.info(
            "responders timed out",
            conversation=self.conversation_id,
            responders=[str(r) for r in responders],
        )
        for step, missing in by_step.items():
            self._missed(step, tuple(missing))
        await self.on_timeout(responders)

    async def _dispatch(self, msg: ACLMessage) -> None:
        sender, token = msg.sender, msg.in_reply_to
        if sender == self.agent.aid and msg.performative in self._sends:
            return  # our own message: the agent is among its receivers
        if sender is None or token is None:
            await self._reject(msg, "not a reply in this conversation")
            return
        key = (sender, token)
        expectation = self._expected.get(key)
        if expectation is None and msg.performative is Performative.FAILURE:
            target = _undelivered_to(msg)
            undelivered = None if target is None else self._expected.pop((target, token))
            if target is not None and undelivered is not None:
                await self._take(undelivered.step, target, msg)
                return
        if expectation is not None:
            if msg.performative in expectation.allowed:
                self._expected.pop(key)
                await self._take(expectation.step, sender, msg)
                await self.on_reply(msg)
            else:
                allowed = ", ".join(sorted(p.value for p in expectation.allowed))
                await self._reject(msg, f"out of sequence: expected one of {allowed}")
            return
        if key in self._closed:
            self._late.append(msg)
            self.agent.log.warning(
                "late reply ignored",
                conversation=self.conversation_id,
                sender=str(sender),
                performative=msg.performative.value,
            )
            await self.on_late(msg)
            return
        await self._reject(msg, "not a reply this conversation awaits")

    async def _reject(self, msg: ACLMessage, reason: str) -> None:
        self._unexpected.append(msg)
        self.agent.log.warning(
            "unexpected message",
            conversation=self.conversation_id,
            sender=str(msg.sender),
            performative=msg.performative.value,
            reason=reason,
        )
        sender = msg.sender
        if msg.performative is not Performative.NOT_UNDERSTOOD and sender not in (
            None,
            self.agent.aid,
        ):
            await self.send(msg.create_reply(Performative.NOT_UNDERSTOOD, content=reason))
        await self.on_unexpected(msg)


def check_opening(
    who: str, message: ACLMessage, acts: Collection[Performative], timeout: float | None
) -> None:
    """Refuse an initiator's opening message that could not start a conversation.

    Every initiator checks the same three things, in this order, so users get the
    same errors from every protocol: the performative is one ``acts`` allows,
    there is at least one receiver, and a deadline exists (``timeout`` or the
    message's ``reply_by``), since no conversation may wait forever.

    Raises:
        ProtocolError: naming ``who``, the field and what was expected.
    """
    if message.performative not in acts:
        names = sorted(p.value for p in acts)
        expected = names[0] if len(names) == 1 else "one of " + ", ".join(names)
        raise ProtocolError(
            f"{who}: performative: expected {expected}, got {message.performative.value}"
        )
    if not message.receivers:
        raise ProtocolError(f"{who}: receivers: expected at least one")
    if message.reply_by is None and timeout is None:
        raise ProtocolError(f"{who}: give a timeout or a reply_by (no conversation waits forever)")


def _undelivered_to(msg: ACLMessage) -> AID | None:
    """The receiver named in the platform's "agent not found" FAILURE, if ``msg`` is one."""
    if msg.sender is None or msg.sender.name != "ams" or not isinstance(msg.content, str):
        return None
    found = _UNDELIVERED.search(msg.content)
    if found is None:
        return None
    try:
        return AID.parse(found.group(1))
    except ValueError:
        return None


class Responder(CyclicBehaviour):
    """The base of every protocol responder: answers conversations through hooks.

    It is routed by ``protocol`` and by the performatives an initiator sends,
    so the agent's own initiators (routed by conversation) never see the
    messages meant for it. Start one with :meth:`start`.

    Invariants: a hook that raises, or returns a reply of a kind the protocol
    does not allow at that step, is logged and answered with ``FAILURE``; a
    message that fits no conversation is answered ``NOT_UNDERSTOOD`` and
    passed to :meth:`on_unexpected`. The responder keeps running either way.
    Hooks run one at a time on the responder's task.
    """

    def __init__(
        self,
        *,
        protocols: Collection[str],
        performatives: Collection[Performative],
        name: str | None,
    ) -> None:
        """Route the responder (subclasses pass their protocol's names and acts)."""
        super().__init__(name=name)
        wanted_protocols = frozenset(protocols)
        wanted_acts = frozenset(performatives)

        def is_for_responder(msg: ACLMessage) -> bool:
            return msg.protocol in wanted_protocols and msg.performative in wanted_acts

        label = f"{sorted(wanted_protocols)}/{sorted(p.value for p in wanted_acts)}"
        self._route = MessageTemplate.custom(is_for_responder, name=label)

    @property
    def route(self) -> MessageTemplate:
        """The template this responder must be added with."""
        return self._route

    def start(self, agent: Agent) -> Self:
        """Add this responder to ``agent`` with its route; return it."""
        agent.add_behaviour(self, self._route)
        return self

    async def on_start(self) -> None:
        """Check the routing (a responder added without its route would eat every message)."""
        if self.template is not self._route:
            raise ProtocolError(
                f"{type(self).__name__} must be routed by its protocol: use "
                "responder.start(agent) or agent.add_behaviour(responder, responder.route)"
            )

    async def on_unexpected(self, msg: ACLMessage) -> None:
        """Called with a message that fits no conversation (it got NOT_UNDERSTOOD)."""

    async def _reject(self, msg: ACLMessage, reason: str) -> None:
        self.agent.log.warning(
            "unexpected message",
            responder=self.name,
            sender=str(msg.sender),
            performative=msg.performative.value,
            reason=reason,
        )
        if msg.sender is not None or msg.reply_to:
            await self.send(msg.create_reply(Performative.NOT_UNDERSTOOD, content=reason))
        await self.on_unexpected(msg)

    def _checked(
        self,
        to: ACLMessage,
        reply: ACLMessage | None,
        allowed: Collection[Performative],
        hook: str,
    ) -> ACLMessage:
        """``reply`` made a proper reply to ``to``, or a FAILURE if it is not allowed."""
        if reply is None or reply.performative not in allowed:
            kinds = ", ".join(sorted(p.value for p in allowed))
            got = "nothing" if reply is None else reply.performative.value
            self.agent.log.error(
                "protocol hook returned a wrong reply",
                responder=self.name,
                hook=hook,
                expected=kinds,
                got=got,
            )
            return to.create_reply(
                Performative.FAILURE, content=f"{hook}: expected one of {kinds}, got {got}"
            )
        fixed = reply.replace(
            conversation_id=to.conversation_id, in_reply_to=to.reply_with, protocol=to.protocol
        )
        if not fixed.receivers:
            fixed = fixed.replace(receivers=to.create_reply(reply.performative).receivers)
        return fixed

    def _failed(self, to: ACLMessage, hook: str, exc: Exception) -> ACLMessage:
        self.agent.log.error("protocol hook raised", responder=self.name, hook=hook, exc_info=exc)
        return to.create_reply(Performative.FAILURE, content=f"{hook} raised {exc!r}")
