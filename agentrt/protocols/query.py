"""FIPA-Query (query-if and query-ref), initiator and responder.

::

    initiator                   responder
      QUERY_IF | QUERY_REF ─────▶
                 ◀────────────── AGREE | REFUSE | NOT_UNDERSTOOD  (AGREE optional)
                 ◀────────────── INFORM | INFORM_IF | INFORM_REF | FAILURE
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

__all__ = ["AchieveResult", "QueryInitiator", "QueryResponder"]

_ACTS = {Performative.QUERY_IF: "fipa-query", Performative.QUERY_REF: "fipa-query"}
_RESULTS = results_of({Performative.INFORM, Performative.INFORM_IF, Performative.INFORM_REF})


class QueryInitiator(_AchieveInitiator):
    """Sends a QUERY_IF or QUERY_REF to its receivers; awaits an :class:`AchieveResult`.

    The answers are in ``result.informs``.
    """

    _acts = _ACTS
    _results = _RESULTS

    def __init__(
        self,
        query: ACLMessage,
        *,
        timeout: float | None = None,
        result_timeout: float | None = None,
        time_base: TimeBase | None = None,
        linger: float = 0.0,
        name: str | None = None,
    ) -> None:
        """Prepare the conversation (it starts when the behaviour runs).

        Args:
            query: the QUERY_IF or QUERY_REF, with receivers and content.
            timeout: seconds (container clock) for the first answer, unless
                ``query.reply_by`` sets the deadline.
            result_timeout: seconds for the answer after an AGREE (default:
                as long as the first step had).
            time_base: maps the clock to ``reply_by`` (default: sampled at start).
            linger: seconds to keep listening, once a deadline passed with
                responders missing, for their late replies (see :class:`Initiator`).
            name: for logs.

        Raises:
            ProtocolError: wrong performative, no receivers, or no deadline.
        """
        super().__init__(
            query,
            timeout=timeout,
            result_timeout=result_timeout,
            time_base=time_base,
            linger=linger,
            name=name,
        )


class QueryResponder(_AchieveResponder):
    """Answers QUERY_IF and QUERY_REF through :meth:`handle_request` and
    :meth:`prepare_result` (override them, or pass ``on_request`` / ``on_result``).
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
            on_request: the first answer (AGREE, REFUSE, NOT_UNDERSTOOD or ``None``).
            on_result: the answer (INFORM, INFORM_IF, INFORM_REF or FAILURE);
                required unless a subclass overrides ``prepare_result``.
            concurrent: prepare each result in its own behaviour, so a slow
                result (a Request-When condition) holds up no other request;
                first answers still go out one at a time, in arrival order.
            name: for logs.
        """
        super().__init__(
            on_request=on_request, on_result=on_result, concurrent=concurrent, name=name
        )
