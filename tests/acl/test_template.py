"""Message templates: each field, custom predicates and the & | ~ algebra."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from agentrt.acl import AID, ACLMessage, MessageTemplate, Performative
from tests.acl.strategies import messages

A = AID("a", "p")
B = AID("b", "p")
MSG = ACLMessage(
    Performative.PROPOSE,
    sender=A,
    receivers=(B,),
    content="7",
    language="json",
    encoding="utf-8",
    ontology="o",
    protocol="fipa-contract-net",
    conversation_id="c1",
    reply_with="r2",
    in_reply_to="r1",
)


def test_each_keyword_matches_its_field_only() -> None:
    cases: list[tuple[MessageTemplate, MessageTemplate]] = [
        (
            MessageTemplate(performative=Performative.PROPOSE),
            MessageTemplate(performative=Performative.CFP),
        ),
        (MessageTemplate(sender=A), MessageTemplate(sender=B)),
        (MessageTemplate(receiver=B), MessageTemplate(receiver=A)),
        (MessageTemplate(language="json"), MessageTemplate(language="sl")),
        (MessageTemplate(encoding="utf-8"), MessageTemplate(encoding="latin-1")),
        (MessageTemplate(ontology="o"), MessageTemplate(ontology="p")),
        (MessageTemplate(protocol="fipa-contract-net"), MessageTemplate(protocol="fipa-request")),
        (MessageTemplate(conversation_id="c1"), MessageTemplate(conversation_id="c2")),
        (MessageTemplate(reply_with="r2"), MessageTemplate(reply_with="r9")),
        (MessageTemplate(in_reply_to="r1"), MessageTemplate(in_reply_to="r9")),
        (MessageTemplate(content="7"), MessageTemplate(content="8")),
    ]
    for matching, other in cases:
        assert matching.match(MSG), matching
        assert not other.match(MSG), other


def test_keywords_together_mean_all_of_them() -> None:
    both = MessageTemplate(performative=Performative.PROPOSE, conversation_id="c1")
    assert both.match(MSG)
    assert not both.match(MSG.replace(conversation_id="c2"))
    assert not both.match(MSG.replace(performative=Performative.INFORM))


def test_none_requires_the_field_to_be_absent() -> None:
    template = MessageTemplate(in_reply_to=None)
    assert not template.match(MSG)
    assert template.match(MSG.replace(in_reply_to=None))


def test_custom_predicates_and_combinators() -> None:
    numeric = MessageTemplate.custom(lambda m: isinstance(m.content, str) and m.content.isdigit())
    propose = MessageTemplate(performative=Performative.PROPOSE)
    assert numeric.match(MSG)
    assert not numeric.match(MSG.replace(content="x"))
    assert (numeric & propose).match(MSG)
    assert not (numeric & ~propose).match(MSG)
    assert (~numeric | propose).match(MSG)
    assert not (~numeric | ~propose).match(MSG)
    assert MessageTemplate.any().match(MSG)
    assert repr(numeric & ~propose) == (
        "(custom(<lambda>) & ~MessageTemplate(performative=<Performative.PROPOSE: 'propose'>))"
    )


_atoms = st.sampled_from(
    [
        MessageTemplate(performative=Performative.INFORM),
        MessageTemplate(conversation_id="c1"),
        MessageTemplate(protocol=None),
        MessageTemplate.custom(lambda m: len(m.receivers) > 1, "multi"),
        MessageTemplate.any(),
    ]
)
templates = st.recursive(
    _atoms,
    lambda inner: st.one_of(
        st.builds(lambda a, b: a & b, inner, inner),
        st.builds(lambda a, b: a | b, inner, inner),
        st.builds(lambda a: ~a, inner),
    ),
    max_leaves=6,
)


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(templates, templates, messages)
def test_algebra_is_boolean_logic(a: MessageTemplate, b: MessageTemplate, m: ACLMessage) -> None:
    assert (a & b).match(m) == (a.match(m) and b.match(m))
    assert (a | b).match(m) == (a.match(m) or b.match(m))
    assert (~a).match(m) == (not a.match(m))
    assert (~(a & b)).match(m) == (~a | ~b).match(m)
    assert (~(a | b)).match(m) == (~a & ~b).match(m)
    assert (~~a).match(m) == a.match(m)


_FIELDS = [
    "performative",
    "sender",
    "language",
    "encoding",
    "ontology",
    "protocol",
    "conversation_id",
    "reply_with",
    "in_reply_to",
    "content",
]


@settings(deadline=None)  # a loaded CI machine must not fail on time
@given(messages, messages, st.sampled_from(_FIELDS))
def test_a_keyword_template_matches_exactly_when_the_field_is_equal(
    m: ACLMessage, other: ACLMessage, field: str
) -> None:
    template = MessageTemplate(**{field: getattr(m, field)})
    assert template.match(m)
    assert template.match(other) == (getattr(other, field) == getattr(m, field))
