"""The public surface of agentrt.acl is pinned."""

import agentrt.acl


def test_acl_exports() -> None:
    assert sorted(agentrt.acl.__all__) == sorted(
        [
            "AID",
            "ACLDecodeError",
            "ACLMessage",
            "Content",
            "Format",
            "JSON_VERSION",
            "MessageTemplate",
            "Performative",
            "dumps",
            "loads",
        ]
    )
    for name in agentrt.acl.__all__:
        assert hasattr(agentrt.acl, name)
