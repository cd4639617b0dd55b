"""The key space maps names to keys in one place and rejects names that are not one chunk."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from agentrt.transport.zenoh_keys import InvalidNameError, PlatformKeys, validate_name

KEYS = PlatformKeys("demo")


def test_every_per_agent_key_sits_under_the_platform_prefix() -> None:
    assert KEYS.inbox("a") == "agentrt/demo/inbox/a"
    assert KEYS.outbox("a") == "agentrt/demo/outbox/a"
    assert KEYS.alive("a") == "agentrt/demo/alive/a"
    assert KEYS.ams("a") == "agentrt/demo/ams/a"
    assert KEYS.df("a") == "agentrt/demo/df/a"
    assert KEYS.world("percept", "a") == "agentrt/demo/world/percept/a"
    assert KEYS.all("outbox") == "agentrt/demo/outbox/*"


@pytest.mark.parametrize("bad", ["", "a/b", "a*", "**", "x$y", "q?", "h#", "sp ace", ".", ".."])
def test_names_that_are_not_one_plain_chunk_are_refused_with_the_reason(bad: str) -> None:
    with pytest.raises(InvalidNameError, match="invalid agent name"):
        KEYS.inbox(bad)


def test_a_bad_platform_name_is_refused() -> None:
    with pytest.raises(InvalidNameError, match="platform name"):
        PlatformKeys("a/b")


def test_unknown_kind_and_foreign_keys_are_refused() -> None:
    with pytest.raises(ValueError, match="unknown key kind"):
        KEYS.all("secret")
    with pytest.raises(ValueError, match="not a per-agent key"):
        KEYS.agent_of("agentrt/other/inbox/a")
    with pytest.raises(ValueError, match="not a per-agent key"):
        KEYS.agent_of("agentrt/demo/world/a")


@given(st.text(alphabet=st.characters(blacklist_characters="/*$?#"), min_size=1))
def test_agent_of_inverts_every_key_function(name: str) -> None:
    try:
        validate_name(name)
    except InvalidNameError:
        return
    for key in (KEYS.inbox, KEYS.outbox, KEYS.alive, KEYS.ams, KEYS.df):
        assert KEYS.agent_of(key(name)) == name
