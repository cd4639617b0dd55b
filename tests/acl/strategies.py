"""Hypothesis strategies for random ACL messages."""

from __future__ import annotations

import string
from datetime import UTC, datetime, timedelta, timezone

from hypothesis import strategies as st

from agentrt.acl import AID, ACLMessage, Performative

_part = st.text(
    alphabet=st.characters(
        blacklist_characters='@ \t\r\n()"', blacklist_categories=("Cs", "Zs", "Cc")
    ),
    min_size=1,
    max_size=12,
)
aids = st.builds(AID, _part, st.none() | _part)
_texts = st.text(alphabet=st.characters(exclude_categories=["Cs"]), max_size=40)
_optional_text = st.none() | _texts
_key_chars = string.ascii_letters + string.digits + "_."
_keys = st.text(alphabet=_key_chars, min_size=1, max_size=8).filter(
    lambda k: k[0] in string.ascii_letters and not k.lower().startswith("x-")
)
_datetimes = st.datetimes(min_value=datetime(1971, 1, 1), max_value=datetime(2999, 12, 31)).map(
    lambda d: d.replace(tzinfo=UTC)
) | st.datetimes(min_value=datetime(1971, 1, 2), max_value=datetime(2999, 12, 30)).map(
    lambda d: d.replace(tzinfo=timezone(timedelta(hours=5, minutes=30)))
)

messages = st.builds(
    ACLMessage,
    performative=st.sampled_from(Performative),
    sender=st.none() | aids,
    receivers=st.lists(aids, max_size=3).map(tuple),
    reply_to=st.lists(aids, max_size=2).map(tuple),
    content=st.none() | _texts | st.binary(max_size=40),
    language=_optional_text,
    encoding=_optional_text,
    ontology=_optional_text,
    protocol=_optional_text,
    conversation_id=_optional_text,
    reply_with=_optional_text,
    in_reply_to=_optional_text,
    reply_by=st.none() | _datetimes,
    user_params=st.dictionaries(_keys, _texts, max_size=3),
)
