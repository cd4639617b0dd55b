"""The public surface of agentrt, agentrt.behaviours and agentrt.transport is pinned."""

from __future__ import annotations

import types

import pytest

import agentrt
import agentrt.behaviours
import agentrt.transport

EXPECTED = {
    agentrt: {
        "AID", "ACLDecodeError", "ACLMessage", "AMSEntry", "Agent", "AgentNameInUseError",
        "AgentSetupError", "AgentState", "AgentStateError", "Behaviour", "Clock", "Container",
        "CyclicBehaviour", "DFEntry", "FSMBehaviour", "FSMError", "FailurePolicy",
        "MailboxStats", "MessageTemplate", "OneShotBehaviour", "ParallelBehaviour",
        "Performative", "RealClock", "SequentialBehaviour", "Service", "TickerBehaviour",
        "VirtualClock", "WHEN_ALL", "WHEN_ANY", "WakerBehaviour",
    },
    agentrt.behaviours: {
        "WHEN_ALL", "WHEN_ANY", "Behaviour", "CyclicBehaviour", "FSMBehaviour",
        "FailurePolicy", "OneShotBehaviour", "ParallelBehaviour", "SequentialBehaviour",
        "TickerBehaviour", "WakerBehaviour", "When",
    },
    agentrt.transport: {
        "AMSEntry", "AMSEvent", "AMSEventKind", "AgentNameInUseError", "ClosedResourceError",
        "DFEntry", "Deliver", "EndOfStream", "InMemoryTransport", "InMemoryWhitePages",
        "InMemoryYellowPages", "Service", "Subscription", "SubscriptionStats", "Transport",
        "TransportClosedError", "WhitePages", "YellowPages", "ZenohTransport", "undeliverable",
    },
}  # fmt: skip


@pytest.mark.parametrize("module", list(EXPECTED), ids=lambda m: m.__name__)
def test_exports_are_pinned(module: types.ModuleType) -> None:
    assert set(module.__all__) == EXPECTED[module]
    assert len(module.__all__) == len(set(module.__all__))
    for name in module.__all__:
        assert getattr(module, name) is not None
