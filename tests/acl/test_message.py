"""Messages and AIDs are immutable values; replies follow FIPA/JADE."""

from __future__ import annotations

import dataclasses
from datetime import UTC, datetime
from types import MappingProxyType

import pytest

from agentrt.acl import AID, ACLMessage, Performative
from agentrt.acl.message import trusted_message

A = AID("a", "p")
B = AID("b", "p")
C = AID("c", "p")


def test_there_are_22_performatives_named_as_fipa_does() -> None:
    assert len(Performative) == 22
    assert Performative("request-whenever") is Performative.REQUEST_WHENEVER
    assert {p.value for p in Performative} >= {"accept-proposal", "not-understood", "proxy"}


def test_aid_prints_name_at_platform_and_is_a_hashable_value() -> None:
    assert str(A) == "a@p"
    assert str(AID("solo")) == "solo"
    assert {AID("a", "p"): 1}[A] == 1
    assert AID.parse("a@p") == A
    assert AID("x").with_platform("q") == AID("x", "q")


@pytest.mark.parametrize("bad", ["", "a@b", "a b", "(a)", 'a"'])
def test_aid_refuses_names_that_would_not_parse_back(bad: str) -> None:
    with pytest.raises(ValueError, match="AID name"):
        AID(bad)


def test_message_is_frozen_equal_by_value_and_hashable() -> None:
    m1 = ACLMessage(Performative.INFORM, sender=A, receivers=[B], user_params={"k": "v"})  # type: ignore[arg-type]
    m2 = ACLMessage(Performative.INFORM, sender=A, receivers=(B,), user_params={"k": "v"})
    assert m1 == m2 and hash(m1) == hash(m2)
    assert m1.receivers == (B,)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m1.content = "x"  # type: ignore[misc]
    with pytest.raises(TypeError):
        m1.user_params["k"] = "w"  # type: ignore[index]


def test_user_params_are_copied_so_the_callers_dict_cannot_change_the_message() -> None:
    params = {"k": "v"}
    msg = ACLMessage(Performative.INFORM, user_params=params)
    params["k"] = "changed"
    assert msg.user_params == {"k": "v"}


def test_reply_by_must_be_timezone_aware() -> None:
    with pytest.raises(ValueError, match="reply_by"):
        ACLMessage(Performative.CFP, reply_by=datetime(2026, 1, 1))


def test_create_reply_follows_fipa() -> None:
    msg = ACLMessage(
        Performative.CFP,
        sender=A,
        receivers=(B, C),
        content="task",
        language="json",
        encoding="utf-8",
        ontology="tasks",
        protocol="fipa-contract-net",
        conversation_id="c1",
        reply_with="r1",
        in_reply_to="older",
    )
    reply = msg.create_reply(Performative.PROPOSE, content="12")
    assert reply.performative is Performative.PROPOSE
    assert reply.receivers == (A,)
    assert reply.sender is None
    assert reply.content == "12"
    assert (reply.language, reply.encoding, reply.ontology) == ("json", "utf-8", "tasks")
    assert (reply.protocol, reply.conversation_id) == ("fipa-contract-net", "c1")
    assert reply.in_reply_to == "r1"
    assert reply.reply_with is None


def test_create_reply_goes_to_reply_to_and_takes_overrides() -> None:
    msg = ACLMessage(Performative.REQUEST, sender=A, reply_to=(C,), reply_with="r")
    reply = msg.create_reply(Performative.AGREE, reply_with="r2", ontology="o")
    assert reply.receivers == (C,)
    assert (reply.reply_with, reply.ontology, reply.in_reply_to) == ("r2", "o", "r")


def test_create_reply_without_anyone_to_answer_is_an_error() -> None:
    with pytest.raises(ValueError, match="neither reply_to nor sender"):
        ACLMessage(Performative.INFORM).create_reply(Performative.AGREE)


def test_with_sender_copies_every_other_field() -> None:
    msg = ACLMessage(
        Performative.QUERY_IF, receivers=(B,), content=b"?", reply_with="r", user_params={"k": "v"}
    )
    sent = msg.with_sender(A)
    assert sent == msg.replace(sender=A)
    assert sent.sender == A and msg.sender is None


def test_trusted_message_sets_each_field_to_its_own_value() -> None:
    # Every field gets a value no other field has, so a setter out of field order shows.
    values = {
        "performative": Performative.CFP,
        "sender": A,
        "receivers": (B,),
        "reply_to": (AID("c", "p"),),
        "content": "body",
        "language": "lang",
        "encoding": "enc",
        "ontology": "onto",
        "protocol": "proto",
        "conversation_id": "conv",
        "reply_with": "rw",
        "in_reply_to": "irt",
        "reply_by": datetime(2026, 1, 2, 3, 4, 5, tzinfo=UTC),
        "user_params": MappingProxyType({"k": "v"}),
    }
    assert list(values) == [f.name for f in dataclasses.fields(ACLMessage)]
    built = trusted_message(*values.values())  # type: ignore[arg-type]
    assert {name: getattr(built, name) for name in values} == values
    assert built == ACLMessage(**values)  # type: ignore[arg-type]
