"""agentrt: a JADE-like agent platform on asyncio, with FIPA-ACL over Eclipse Zenoh.

The names most programs need are re-exported here: agents, containers,
behaviours, ACL values, clocks and the directory types.
"""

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
