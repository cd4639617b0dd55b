"""agentrt: a JADE-like agent platform on asyncio, with FIPA-ACL over Eclipse Zenoh.

The names most programs need are re-exported here: agents, containers,
behaviours, ACL values, clocks and the directory types.

Each name is imported on first access (a module ``__getattr__``), so that
``import agentrt.<module>`` costs only what that module needs: an agent
process does not pay for parts of the platform it never touches.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from agentrt._exceptions import AgentSetupError, AgentStateError, FSMError
    from agentrt.acl import AID, ACLDecodeError, ACLMessage, MessageTemplate, Performative
    from agentrt.agent import Agent
    from agentrt.behaviours import (
        WHEN_ALL,
        WHEN_ANY,
        Behaviour,
        CyclicBehaviour,
        FailurePolicy,
        FSMBehaviour,
        OneShotBehaviour,
        ParallelBehaviour,
        SequentialBehaviour,
        TickerBehaviour,
        WakerBehaviour,
    )
    from agentrt.clock import Clock, RealClock, VirtualClock
    from agentrt.container import Container
    from agentrt.mailbox import MailboxStats
    from agentrt.state import AgentState
    from agentrt.transport import AgentNameInUseError, AMSEntry, DFEntry, Service

_EXPORTS: dict[str, str] = {
    **dict.fromkeys(("AgentSetupError", "AgentStateError", "FSMError"), "agentrt._exceptions"),
    **dict.fromkeys(
        ("AID", "ACLDecodeError", "ACLMessage", "MessageTemplate", "Performative"), "agentrt.acl"
    ),
    "Agent": "agentrt.agent",
    **dict.fromkeys(
        (
            "WHEN_ALL",
            "WHEN_ANY",
            "Behaviour",
            "CyclicBehaviour",
            "FailurePolicy",
            "FSMBehaviour",
            "OneShotBehaviour",
            "ParallelBehaviour",
            "SequentialBehaviour",
            "TickerBehaviour",
            "WakerBehaviour",
        ),
        "agentrt.behaviours",
    ),
    **dict.fromkeys(("Clock", "RealClock", "VirtualClock"), "agentrt.clock"),
    "Container": "agentrt.container",
    "MailboxStats": "agentrt.mailbox",
    "AgentState": "agentrt.state",
    **dict.fromkeys(("AgentNameInUseError", "AMSEntry", "DFEntry", "Service"), "agentrt.transport"),
}
"""Each public name, by the module it is imported from on first access."""


def __getattr__(name: str) -> object:
    """Import the module that defines ``name`` on first access (see the docstring)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # later accesses skip this function
    return value


def __dir__() -> list[str]:
    """The module's names, including the exports not imported yet."""
    return sorted({*globals(), *_EXPORTS})


__all__ = [
    "AID",
    "ACLDecodeError",
    "ACLMessage",
    "AMSEntry",
    "Agent",
    "AgentNameInUseError",
    "AgentSetupError",
    "AgentState",
    "AgentStateError",
    "Behaviour",
    "Clock",
    "Container",
    "CyclicBehaviour",
    "DFEntry",
    "FSMBehaviour",
    "FSMError",
    "FailurePolicy",
    "MailboxStats",
    "MessageTemplate",
    "OneShotBehaviour",
    "ParallelBehaviour",
    "Performative",
    "RealClock",
    "SequentialBehaviour",
    "Service",
    "TickerBehaviour",
    "VirtualClock",
    "WHEN_ALL",
    "WHEN_ANY",
    "WakerBehaviour",
]
