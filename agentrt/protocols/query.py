"""FIPA-Query (query-if and query-ref), initiator and responder.

::

    initiator                   responder
      QUERY_IF | QUERY_REF ─────▶
                 ◀────────────── AGREE | REFUSE | NOT_UNDERSTOOD  (AGREE optional)
                 ◀────────────── INFORM | INFORM_IF | INFORM_REF | FAILURE
"""

from __future__ import annotations

from agentrt.acl.performative import Performative
from agentrt.protocols._achieve import (
    AchieveResult,
    _AchieveInitiator,
    _AchieveResponder,
    results_of,
)

__all__ = ["AchieveResult", "QueryInitiator", "QueryResponder"]

_ACTS = {Performative.QUERY_IF: "fipa-query", Performative.QUERY_REF: "fipa-query"}
_RESULTS = results_of({Performative.INFORM, Performative.INFORM_IF, Performative.INFORM_REF})


class QueryInitiator(_AchieveInitiator):
    """Sends a QUERY_IF or QUERY_REF to its receivers; awaits an :class:`AchieveResult`.

    The answers are in ``result.informs``.
    """

    _acts = _ACTS
    _results = _RESULTS


class QueryResponder(_AchieveResponder):
    """Answers QUERY_IF and QUERY_REF through :meth:`handle_request` and
    :meth:`prepare_result` (override them, or pass ``on_request`` / ``on_result``).
    """

    _acts = _ACTS
    _results = _RESULTS
