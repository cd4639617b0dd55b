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

from agentrt.acl.performative import Performative
from agentrt.protocols._achieve import (
    AchieveResult,
    _AchieveInitiator,
    _AchieveResponder,
    results_of,
)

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
