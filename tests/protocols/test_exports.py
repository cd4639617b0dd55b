"""The public surface of agentrt.protocols is pinned."""

from __future__ import annotations

import agentrt.protocols

EXPECTED = {
    "Accept", "AcceptHandler", "AchieveResult", "CfpHandler", "ContractNetInitiator",
    "ContractNetResponder", "ContractNetResult", "ConversationFailedError", "Decider",
    "Decision", "Initiator", "Iterate", "ProposalHandler", "ProposeInitiator",
    "ProposeResponder", "ProposeResult", "ProtocolError", "QueryInitiator", "QueryResponder",
    "RejectHandler", "RequestHandler", "RequestInitiator", "RequestResponder", "Responder",
    "ResultHandler", "Round", "SubscribeHandler", "SubscriptionInitiator",
    "SubscriptionResponder", "SubscriptionResult", "TimeBase",
}  # fmt: skip


def test_exports_are_pinned() -> None:
    exported = agentrt.protocols.__all__
    assert set(exported) == EXPECTED
    assert len(exported) == len(set(exported))
    for name in exported:
        assert getattr(agentrt.protocols, name) is not None
