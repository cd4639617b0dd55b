"""TimeBase: the clock-to-instant mapping behind reply_by."""

from __future__ import annotations

import doctest
from datetime import UTC, datetime, timedelta, timezone

import pytest
from hypothesis import given
from hypothesis import strategies as st

import agentrt.protocols.timebase
from agentrt import VirtualClock
from agentrt.protocols import TimeBase

BASE = TimeBase(datetime(2026, 12, 13, tzinfo=UTC), 50.0)


def test_docstring_examples() -> None:
    failures, _ = doctest.testmod(agentrt.protocols.timebase)
    assert failures == 0


@given(st.floats(min_value=-1e6, max_value=1e6, allow_nan=False))
def test_clock_time_survives_the_round_trip(t: float) -> None:
    assert BASE.to_clock(BASE.to_datetime(t)) == pytest.approx(t, abs=1e-5)


def test_instants_in_any_timezone_are_the_same_moment() -> None:
    plus_two = timezone(timedelta(hours=2))
    assert BASE.to_clock(datetime(2026, 12, 13, 2, 0, 1, tzinfo=plus_two)) == 51.0


def test_a_naive_wall_time_is_refused() -> None:
    with pytest.raises(ValueError, match="timezone-aware"):
        TimeBase(datetime(2026, 12, 13), 0.0)


def test_sample_pairs_the_clock_with_now() -> None:
    before = datetime.now(UTC)
    base = TimeBase.sample(VirtualClock(start=7.0))
    assert base.clock == 7.0 and before <= base.wall <= datetime.now(UTC)
