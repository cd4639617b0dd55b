"""The engine shared by FIPA-Request, Request-When and Query (JADE's AchieveRE).

Initiator sends the act; each responder answers AGREE, REFUSE or
NOT_UNDERSTOOD, or skips the AGREE step and answers with the result at once;
after an AGREE the result (an INFORM kind, or FAILURE) follows.
"""

from __future__ import annotations

from collections.abc import Awaitable, Callable, Collection
from dataclasses import dataclass
from typing import final

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.behaviours.simple import OneShotBehaviour
from agentrt.protocols._exceptions import ProtocolError
from agentrt.protocols.conversation import Initiator, Responder, check_opening
from agentrt.protocols.timebase import TimeBase

__all__ = ["AchieveResult", "RequestHandler", "ResultHandler"]

P = Performative

RequestHandler = Callable[[ACLMessage], Awaitable[ACLMessage | None]]
"""A responder's first answer to a request: AGREE, REFUSE, NOT_UNDERSTOOD, or
``None`` (no AGREE step: go straight to the result)."""

ResultHandler = Callable[[ACLMessage], Awaitable[ACLMessage]]
"""A responder's result for a request it did not refuse (an INFORM kind or FAILURE)."""

_RESPONSES = frozenset({P.AGREE, P.REFUSE, P.NOT_UNDERSTOOD})


@final
@dataclass(frozen=True, slots=True)
class AchieveResult:
    """How a Request, Request-When or Query conversation ended.

    Every message appears once, in arrival order. A responder is in exactly
    one of ``refused``, ``not_understood``, ``informs``, ``failures`` or
    ``timed_out`` (``agreed`` is the extra record of the AGREE step).

    Attributes:
        conversation_id: the conversation.
        agreed: the AGREE messages.
        refused: the REFUSE messages.
        not_understood: the NOT_UNDERSTOOD messages.
        informs: the results (INFORM, or INFORM-IF / INFORM-REF for queries).
        failures: the FAILURE messages (including the platform's "agent not
            found").
        timed_out: responders that missed a deadline (the response or the result).
        late: replies that came after their deadline, ignored.
        unexpected: messages that fit no step, answered NOT_UNDERSTOOD.
    """

    conversation_id: str
    agreed: tuple[ACLMessage, ...]
    refused: tuple[ACLMessage, ...]
    not_understood: tuple[ACLMessage, ...]
    informs: tuple[ACLMessage, ...]
    failures: tuple[ACLMessage, ...]
    timed_out: tuple[AID, ...]
    late: tuple[ACLMessage, ...]
    unexpected: tuple[ACLMessage, ...]


class _AchieveInitiator(Initiator[AchieveResult]):
    """Sends one act to its receivers and collects responses and results."""

    _acts: dict[Performative, str]  # the acts this class sends, with their protocol
    _results: frozenset[Performative]
    _sends = frozenset({P.REQUEST, P.REQUEST_WHEN, P.QUERY_IF, P.QUERY_REF})

    def __init__(
        self,
        message: ACLMessage,
        *,
        timeout: float | None = None,
        result_timeout: float | None = None,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the conversation (it starts when the behaviour runs).

        Args:
            message: the act to send (one of the class's acts: REQUEST or
                REQUEST_WHEN, QUERY_IF or QUERY_REF), with its receivers and
                content; its ``conversation_id`` is kept when set.
            timeout: seconds (container clock) for the first answer, unless
                ``message.reply_by`` sets the deadline.
            result_timeout: seconds for the result after an AGREE (default:
                as long as the first step had).
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: wrong performative, no receivers, or no deadline.
        """
        check_opening(type(self).__name__, message, self._acts, timeout)
        protocol = self._acts[message.performative]
        super().__init__(
            protocol=protocol,
            conversation_id=message.conversation_id,
            time_base=time_base,
            linger=linger,
            name=name,
        )
        self.message = message
        self._timeout = timeout
        self._result_timeout = result_timeout
        self._result_delay = 0.0
        self._agreed: list[ACLMessage] = []
        self._refused: list[ACLMessage] = []
        self._not_understood: list[ACLMessage] = []
        self._informs: list[ACLMessage] = []
        self._failures: list[ACLMessage] = []

    async def _open(self) -> None:
        msg = self.message
        deadline = self._deadline(msg.reply_by, self._timeout)
        self._result_delay = (
            self._result_timeout
            if self._result_timeout is not None
            else max(0.0, deadline - self.clock.now())
        )
        token = self._token()
        self._expect(msg.receivers, token, "response", _RESPONSES | self._results, deadline)
        await self.send(
            msg.replace(
                protocol=self.protocol,
                conversation_id=self.conversation_id,
                reply_with=token,
                reply_by=self.time_base.to_datetime(deadline),
            )
        )

    async def _take(self, step: str, responder: AID, msg: ACLMessage) -> None:
        act = msg.performative
        if act is P.AGREE:
            self._agreed.append(msg)
            token = msg.in_reply_to
            assert token is not None
            deadline = self.clock.now() + self._result_delay
            self._expect((responder,), token, "result", self._results, deadline)
        elif act is P.REFUSE:
            self._refused.append(msg)
        elif act is P.NOT_UNDERSTOOD:
            self._not_understood.append(msg)
        elif act is P.FAILURE:
            self._failures.append(msg)
        else:
            self._informs.append(msg)

    def _build_result(self) -> AchieveResult:
        return AchieveResult(
            conversation_id=self.conversation_id,
            agreed=tuple(self._agreed),
            refused=tuple(self._refused),
            not_understood=tuple(self._not_understood),
            informs=tuple(self._informs),
            failures=tuple(self._failures),
            timed_out=tuple(self._timed_out),
            late=tuple(self._late),
            unexpected=tuple(self._unexpected),
        )


class _AchieveResponder(Responder):
    """Answers each act: optional first response, then the result."""

    _acts: dict[Performative, str]
    _results: frozenset[Performative]

    def __init__(
        self,
        *,
        on_request: RequestHandler | None = None,
        on_result: ResultHandler | None = None,
        concurrent: bool = False,
        name: str | None = None,
    ) -> None:
        """Configure the responder.

        Args:
            on_request: the first answer (see :meth:`handle_request`).
            on_result: the result, an INFORM kind or FAILURE (see
                :meth:`prepare_result`); required unless a subclass overrides
                ``prepare_result``.
            concurrent: prepare each result in its own behaviour, so a slow
                result (a Request-When condition) holds up no other request;
                first answers still go out one at a time, in arrival order.
            name: for logs.
        """
        if on_result is None and type(self).prepare_result is _AchieveResponder.prepare_result:
            raise ProtocolError(
                f"{type(self).__name__}: give on_result= or override prepare_result()"
            )
        super().__init__(
            protocols=set(self._acts.values()), performatives=set(self._acts), name=name
        )
        self._on_request = on_request
        self._on_result = on_result
        self.concurrent = concurrent

    async def handle_request(self, request: ACLMessage) -> ACLMessage | None:
        """The first answer: AGREE, REFUSE or NOT_UNDERSTOOD (``None``: no AGREE step).

        Returning an INFORM kind or FAILURE here answers at once, without
        :meth:`prepare_result`. Default: the ``on_request`` callback, else ``None``.
        """
        if self._on_request is not None:
            return await self._on_request(request)
        return None

    async def prepare_result(self, request: ACLMessage) -> ACLMessage:
        """The result for a request not refused: an INFORM kind or FAILURE.

        Default: the ``on_result`` callback. For Request-When, this is where
        to wait for the condition.
        """
        assert self._on_result is not None
        return await self._on_result(request)

    async def run(self) -> None:
        """Answer one incoming request (its result in its own behaviour when concurrent)."""
        request = await self.receive()
        assert request is not None
        if self._acts.get(request.performative) != request.protocol:
            await self._reject(
                request, f"{request.performative.value} does not open {request.protocol}"
            )
            return
        try:
            first = await self.handle_request(request)
        except Exception as exc:
            await self.send(self._failed(request, "handle_request", exc))
            return
        if first is not None:
            reply = self._checked(request, first, _RESPONSES | self._results, "handle_request")
            await self.send(reply)
            if reply.performative is not P.AGREE:
                return
        if self.concurrent:
            self.agent.add_behaviour(_Result(self, request))
        else:
            await self._send_result(request)

    async def _send_result(self, request: ACLMessage) -> None:
        try:
            result: ACLMessage | None = await self.prepare_result(request)
        except Exception as exc:
            await self.send(self._failed(request, "prepare_result", exc))
            return
        await self.send(self._checked(request, result, self._results, "prepare_result"))


@final
class _Result(OneShotBehaviour):
    """Prepares and sends one request's result, beside the responder (``concurrent=True``)."""

    def __init__(self, responder: _AchieveResponder, request: ACLMessage) -> None:
        super().__init__(name=f"{responder.name}/{request.conversation_id}")
        self._responder = responder
        self._request = request

    async def run(self) -> None:
        """Send the result (hook errors become FAILURE replies, as inline)."""
        await self._responder._send_result(self._request)


def results_of(kinds: Collection[Performative]) -> frozenset[Performative]:
    """The result acts: ``kinds`` plus FAILURE."""
    return frozenset(kinds) | {P.FAILURE}
