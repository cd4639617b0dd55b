"""Transports: how messages travel and where the white and yellow pages live.

The container depends only on :class:`Transport` (and the directory Protocols
it provides). This package holds the contract and the in-memory
implementation; network adapters live in their own modules.
"""

from agentrt.transport._exceptions import (
    AgentNameInUseError,
    ClosedResourceError,
    EndOfStream,
    TransportClosedError,
)
from agentrt.transport.base import Deliver, Transport, undeliverable
from agentrt.transport.directory import (
    AMSEntry,
    AMSEvent,
    AMSEventKind,
    DFEntry,
    Service,
    WhitePages,
    YellowPages,
)
from agentrt.transport.memory import InMemoryTransport, InMemoryWhitePages, InMemoryYellowPages
from agentrt.transport.subscription import Subscription, SubscriptionStats

__all__ = [
    "AMSEntry",
    "AMSEvent",
    "AMSEventKind",
    "AgentNameInUseError",
    "ClosedResourceError",
    "DFEntry",
    "Deliver",
    "EndOfStream",
    "InMemoryTransport",
    "InMemoryWhitePages",
    "InMemoryYellowPages",
    "Service",
    "Subscription",
    "SubscriptionStats",
    "Transport",
    "TransportClosedError",
    "WhitePages",
    "YellowPages",
    "undeliverable",
]
