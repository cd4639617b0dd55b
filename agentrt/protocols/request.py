"""FIPA-Request and FIPA-Request-When, initiator and responder.

::

    initiator                responder
      REQUEST ───────────────▶
              ◀─────────────── AGREE | REFUSE | NOT_UNDERSTOOD   (AGREE optional)
              ◀─────────────── INFORM (done / result) | FAILURE

A ``REQUEST_WHEN`` message runs FIPA-Request-When: the responder agrees and
informs once its condition holds (it waits inside :meth:`prepare_result`).
"""

from __future__ import annotations

from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.protocols._achieve import (
    AchieveResult,
    RequestHandler,
    ResultHandler,
    _AchieveInitiator,
    _AchieveResponder,
    results_of,
)
from agentrt.protocols.timebase import TimeBase

__all__ = ["AchieveResult", "RequestInitiator", "RequestResponder"]

_ACTS = {
    Performative.REQUEST: "fipa-request",
    Performative.REQUEST_WHEN: "fipa-request-when",
}
_RESULTS = results_of({Performative.INFORM})


class RequestInitiator(_AchieveInitiator):
    """Sends a REQUEST (or REQUEST_WHEN) to its receivers; awaits an :class:`AchieveResult`.

    ::

        request = ACLMessage(Performative.REQUEST, receivers=(AID("arm"),), content="open")
        result = await RequestInitiator(request, timeout=2.0).start(agent).result()
    """

    _acts = _ACTS
    _results = _RESULTS

    def __init__(
        self,
        request: ACLMessage,
        *,
        timeout: float | None = None,
        result_timeout: float | None = None,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the conversation (it starts when the behaviour runs).

        Args:
            request: the REQUEST or REQUEST_WHEN, with its receivers and
                content; its ``conversation_id`` is kept when set.
            timeout: seconds (container clock) for the first answer, unless
                ``request.reply_by`` sets the deadline.
            result_timeout: seconds for the result after an AGREE (default:
                as long as the first step had).
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: wrong performative, no receivers, or no deadline.
        """
        super().__init__(
            request,
            timeout=timeout,
            result_timeout=result_timeout,
            time_base=time_base,
            linger=linger,
            name=name,
        )


class RequestResponder(_AchieveResponder):
    """Answers REQUEST and REQUEST_WHEN through :meth:`handle_request` and
    :meth:`prepare_result` (override them, or pass ``on_request`` / ``on_result``).

    ::

        async def open_gripper(request: ACLMessage) -> ACLMessage:
            return request.create_reply(Performative.INFORM, "done")

        RequestResponder(on_result=open_gripper).start(agent)
    """

    _acts = _ACTS
    _results = _RESULTS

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
            on_result: the result (see :meth:`prepare_result`); required
                unless a subclass overrides ``prepare_result``.
            concurrent: prepare each result in its own behaviour, so a slow
                result (a Request-When condition) holds up no other request;
                first answers still go out one at a time, in arrival order.
            name: for logs.
        """
        super().__init__(
            on_request=on_request, on_result=on_result, concurrent=concurrent, name=name
        )
