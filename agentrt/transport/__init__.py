"""Transports: how messages travel and where the white and yellow pages live.

The container depends only on :class:`Transport` (and the directory Protocols
it provides). This package holds the contract and the in-memory
implementation; network adapters live in their own modules.

``ZenohTransport`` is exported too, but loaded on first access (a module
``__getattr__``), so that a process using only the in-memory transport never
imports zenoh.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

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

if TYPE_CHECKING:
    from agentrt.transport.zenoh_transport import ZenohTransport

_LAZY = {"ZenohTransport": "agentrt.transport.zenoh_transport"}
"""Exports that import zenoh, by the module that defines them."""


def __getattr__(name: str) -> object:
    """Load a zenoh-backed export on first access (see the module docstring)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # later accesses skip this function
    return value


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
    "ZenohTransport",
    "undeliverable",
]
