"""The JSON and FIPA codecs: exact round trips and precise errors on bad bytes."""

from __future__ import annotations

import base64
import json
from datetime import UTC, datetime

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agentrt.acl import (
    AID,
    JSON_VERSION,
    ACLDecodeError,
    ACLMessage,
    Format,
    Performative,
    dumps,
    loads,
)
from tests.acl.strategies import messages

A = AID("a", "p")
B = AID("b", "p")


def _reference_json(msg: ACLMessage) -> bytes:
    """The wire format as its definition states it, built the slow, obvious way."""
    obj: dict[str, object] = {"v": JSON_VERSION, "performative": msg.performative.value}
    if msg.sender is not None:
        obj["sender"] = str(msg.sender)
    obj["receivers"] = [str(a) for a in msg.receivers]
    if msg.reply_to:
        obj["reply_to"] = [str(a) for a in msg.reply_to]
    if isinstance(msg.content, str):
        obj["content"] = msg.content
    elif msg.content is not None:
        obj["content_b64"] = base64.b64encode(msg.content).decode("ascii")
    for attr in (
        "reply_with",
        "in_reply_to",
        "language",
        "encoding",
        "ontology",
        "protocol",
        "conversation_id",
    ):
        if getattr(msg, attr) is not None:
            obj[attr] = getattr(msg, attr)
    if msg.reply_by is not None:
        obj["reply_by"] = msg.reply_by.isoformat()
    if msg.user_params:
        obj["user_params"] = dict(msg.user_params)
    return json.dumps(obj, ensure_ascii=False, separators=(",", ":")).encode("utf-8")


@settings(deadline=None)
@given(messages)
def test_json_writes_exactly_the_bytes_of_its_definition(msg: ACLMessage) -> None:
    assert dumps(msg) == _reference_json(msg)


def test_json_reads_what_json_loads_reads_beyond_plain_utf8() -> None:
    text = dumps(ACLMessage(Performative.INFORM, receivers=(B,), content="h\u00e9")).decode()
    for data in (text.encode("utf-8-sig"), text.encode("utf-16")):
        assert loads(data) == ACLMessage(Performative.INFORM, receivers=(B,), content="h\u00e9")


def test_a_bad_agent_name_is_refused_every_time_it_arrives() -> None:
    data = b'{"v":1,"performative":"inform","receivers":["a(b@p"]}'
    for _ in range(2):  # parsed names are memoised; refusals must not be
        with pytest.raises(ACLDecodeError) as info:
            loads(data)
        assert info.value.field == "receivers[0]"


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(messages)
def test_json_round_trip_is_exact(msg: ACLMessage) -> None:
    assert loads(dumps(msg)) == msg


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(messages)
def test_fipa_round_trip_is_exact(msg: ACLMessage) -> None:
    back = loads(dumps(msg, format="fipa"), format="fipa")
    assert back == msg
    assert type(back.content) is type(msg.content)


def test_fipa_prints_as_jade_does() -> None:
    msg = ACLMessage(
        Performative.REQUEST, sender=A, receivers=(B,), content="do x", conversation_id="c1"
    )
    assert dumps(msg, format="fipa") == (
        b"(request :sender (agent-identifier :name a@p) "
        b':receiver (set (agent-identifier :name b@p)) :content "do x" :conversation-id c1)'
    )


def test_fipa_parses_jade_output_with_uppercase_and_addresses() -> None:
    text = (
        b"(REQUEST\n :sender  ( agent-identifier :name a@p"
        b"  :addresses (sequence http://h:7778/acc ))\n"
        b' :receiver  (set ( agent-identifier :name b@p ) )\n :content  "(ping)" \n'
        b" :reply-with r1 :language fipa-sl  :ontology o :protocol fipa-request"
        b' :conversation-id c7 :reply-by 20261213T210534123Z :X-JADE-hint "1" )'
    )
    msg = loads(text, format="fipa")
    assert msg.performative is Performative.REQUEST
    assert msg.sender == A and msg.receivers == (B,)
    assert msg.content == "(ping)"
    assert msg.reply_by == datetime(2026, 12, 13, 21, 5, 34, 123000, tzinfo=UTC)
    assert msg.user_params == {"JADE-hint": "1"}


def test_bytes_content_travels_base64_in_json_and_length_prefixed_in_fipa() -> None:
    msg = ACLMessage(Performative.INFORM, receivers=(B,), content=b"\x00\xff)")
    assert b'"content_b64":"AP8p"' in dumps(msg)
    assert b':content #3"\x00\xff)' in dumps(msg, format="fipa")


def test_json_is_versioned() -> None:
    data = dumps(ACLMessage(Performative.INFORM, receivers=(B,)))
    assert data.startswith(b'{"v":%d,' % JSON_VERSION)
    with pytest.raises(ACLDecodeError) as info:
        loads(data.replace(b'"v":1', b'"v":99'))
    assert info.value.field == "v"


@pytest.mark.parametrize(
    ("data", "field", "expected"),
    [
        (b"\xff\xfe", "message", "a UTF-8 JSON object"),
        (b"[1]", "message", "a JSON object"),
        (b'{"v":1,"performative":"shout"}', "performative", "a FIPA performative"),
        (b'{"v":1,"performative":"inform","sender":7}', "sender", "an agent name"),
        (b'{"v":1,"performative":"inform","receivers":["a b"]}', "receivers[0]", "an agent name"),
        (b'{"v":1,"performative":"inform","content":3}', "content", "a string"),
        (b'{"v":1,"performative":"inform","content_b64":"!!"}', "content_b64", "a base64"),
        (b'{"v":1,"performative":"inform","reply_by":"tomorrow"}', "reply_by", "an ISO 8601"),
        (b'{"v":1,"performative":"inform","user_params":{"a":1}}', "user_params", "an object"),
        (b'{"v":1,"performative":"inform","colour":"red"}', "colour", "a known parameter"),
        (b'{"v":1,"performative":"inform","protocol":["x"]}', "protocol", "a string"),
        (b'{"v":1,"performative":"inform","protocol":null}', "protocol", "a string"),
        (b'{"v":1,"performative":"inform","sender":null}', "sender", "an agent name"),
        (b'{"v":1,"performative":"inform","receivers":"b@p"}', "receivers", "a list"),
        (b'{"v":1,"performative":"inform","reply_to":["b@p",1]}', "reply_to[1]", "an agent"),
        (b'{"v":1,"performative":7}', "performative", "a FIPA performative"),
        (b'{"v":1,"performative":"inform","content":"a","content_b64":""}', "content_b64", "only"),
        (b'{"v":"1","performative":"inform"}', "v", "version 1"),
    ],
)
def test_json_errors_name_field_and_expectation(data: bytes, field: str, expected: str) -> None:
    with pytest.raises(ACLDecodeError) as info:
        loads(data)
    assert info.value.field == field
    assert info.value.expected.startswith(expected)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("data", "field", "expected"),
    [
        (b"", "message", "'('"),
        (b"(shout)", "performative", "a FIPA performative"),
        (b"(inform :colour red)", "parameter", "a FIPA message parameter"),
        (b'(inform :content "open', "content", "a closing '\"'"),
        (b'(inform :content #9"abc)', "content", "9 bytes of content"),
        (b"(inform :sender (person :name a))", "sender", "(agent-identifier ...)"),
        (b"(inform :sender (agent-identifier :name a@))", "sender :name", "an agent name"),
        (b"(inform :receiver (agent-identifier :name a))", "receiver", "(set ...)"),
        (b"(inform :reply-by soon)", "reply-by", "a FIPA date-time"),
        (b"(inform :protocol p :protocol q)", "protocol", "each parameter at most once"),
        (b"(inform) trailing", "message", "end of input"),
        (b"(inform :language (x))", "language", "a word or a quoted string"),
    ],
)
def test_fipa_errors_name_field_position_and_expectation(
    data: bytes, field: str, expected: str
) -> None:
    with pytest.raises(ACLDecodeError) as info:
        loads(data, format="fipa")
    assert info.value.field == field
    assert info.value.expected.startswith(expected)
    assert info.value.position is not None


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(messages)
def test_truncated_bytes_never_raise_anything_but_decode_errors(msg: ACLMessage) -> None:
    formats: tuple[Format, ...] = ("json", "fipa")
    for fmt in formats:
        data = dumps(msg, format=fmt)
        for cut in range(0, len(data), max(1, len(data) // 7)):
            try:
                loads(data[:cut], format=fmt)
            except ACLDecodeError:
                pass


def test_unknown_format_is_refused() -> None:
    with pytest.raises(ValueError, match="format"):
        dumps(ACLMessage(Performative.INFORM), format="xml")  # type: ignore[arg-type]


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(st.binary(max_size=200))
def test_random_bytes_never_raise_anything_but_decode_errors(data: bytes) -> None:
    formats: tuple[Format, ...] = ("json", "fipa")
    for fmt in formats:
        try:
            loads(data, format=fmt)
        except ACLDecodeError:
            pass


@pytest.mark.parametrize("fmt", ["json", "fipa"])
def test_deep_nesting_and_non_bytes_are_decode_errors(fmt: Format) -> None:
    deep = b"[" * 100_000
    if fmt == "fipa":
        deep = b"(inform :sender (agent-identifier :addresses " + b"(" * 100_000
    with pytest.raises(ACLDecodeError):
        loads(deep, format=fmt)
    with pytest.raises(ACLDecodeError, match="expected bytes"):
        loads("text", format=fmt)  # type: ignore[arg-type]


def test_control_characters_end_a_fipa_word() -> None:
    with pytest.raises(ACLDecodeError, match="X-bad at byte 14: expected a word"):
        loads(b"(inform :X-bad\x00key x)", format="fipa")


def test_user_params_differing_only_in_case_round_trip_in_fipa() -> None:
    msg = ACLMessage(
        performative=Performative.INFORM, sender=A, receivers=(B,), user_params={"R": "", "r": "x"}
    )
    assert loads(dumps(msg, format="fipa"), format="fipa") == msg


def test_a_repeated_user_param_is_refused_in_fipa() -> None:
    with pytest.raises(ACLDecodeError, match="each parameter at most once"):
        loads(b'(inform :X-r "a" :X-r "b")', format="fipa")
