"""FIPA interaction protocols as ready behaviours (the JADE protocol library).

Each protocol family has an initiator and a responder:

* :mod:`~agentrt.protocols.request`: FIPA-Request and Request-When;
* :mod:`~agentrt.protocols.query`: FIPA-Query (query-if, query-ref);
* :mod:`~agentrt.protocols.contract_net`: Contract-Net and Iterated Contract-Net;
* :mod:`~agentrt.protocols.propose`: FIPA-Propose;
* :mod:`~agentrt.protocols.subscribe`: FIPA-Subscribe.

Start an initiator with ``initiator.start(agent)`` and ``await
initiator.result()`` for a frozen result value; start a responder with
``responder.start(agent)``. Both only send and receive through the agent, so
they run unchanged over any transport. Deadlines are on the container's clock
and travel as ``reply_by`` (see :class:`TimeBase`).
"""

from agentrt.protocols._achieve import AchieveResult, RequestHandler, ResultHandler
from agentrt.protocols._exceptions import ConversationFailedError, ProtocolError
from agentrt.protocols.contract_net import (
    Accept,
    AcceptHandler,
    CfpHandler,
    ContractNetInitiator,
    ContractNetResponder,
    ContractNetResult,
    Decider,
    Decision,
    Iterate,
    RejectHandler,
    Round,
)
from agentrt.protocols.conversation import Initiator, Responder
from agentrt.protocols.propose import (
    ProposalHandler,
    ProposeInitiator,
    ProposeResponder,
    ProposeResult,
)
from agentrt.protocols.query import QueryInitiator, QueryResponder
from agentrt.protocols.request import RequestInitiator, RequestResponder
from agentrt.protocols.subscribe import (
    SubscribeHandler,
    SubscriptionInitiator,
    SubscriptionResponder,
    SubscriptionResult,
)
from agentrt.protocols.timebase import TimeBase

__all__ = [
    "Accept",
    "AcceptHandler",
    "AchieveResult",
    "CfpHandler",
    "ContractNetInitiator",
    "ContractNetResponder",
    "ContractNetResult",
    "ConversationFailedError",
    "Decider",
    "Decision",
    "Initiator",
    "Iterate",
    "ProposalHandler",
    "ProposeInitiator",
    "ProposeResponder",
    "ProposeResult",
    "ProtocolError",
    "QueryInitiator",
    "QueryResponder",
    "RejectHandler",
    "RequestHandler",
    "RequestInitiator",
    "RequestResponder",
    "Responder",
    "ResultHandler",
    "Round",
    "SubscribeHandler",
    "SubscriptionInitiator",
    "SubscriptionResponder",
    "SubscriptionResult",
    "TimeBase",
]
