"""The initiator's book of awaited replies: counts, deadlines, stale heap entries."""

from __future__ import annotations

import math

from agentrt import AID, Performative
from agentrt.protocols.conversation import _Awaited, _Expectation

A, B, C = AID("a", "p"), AID("b", "p"), AID("c", "p")
ANY = frozenset({Performative.INFORM})


def expect(step: str, deadline: float) -> _Expectation:
    return _Expectation(step, ANY, deadline)


def test_counts_follow_adds_pops_and_re_expectations() -> None:
    book = _Awaited()
    book.add((A, "t1"), expect("propose", 5.0))
    book.add((B, "t1"), expect("propose", 5.0))
    assert book.count("propose") == 2 and bool(book)
    book.add((A, "t1"), expect("result", 9.0))  # the same reply token, next step
    assert (book.count("propose"), book.count("result")) == (1, 1)
    assert book.keys("propose") == ((B, "t1"),)
    assert book.pop((B, "t1")) is not None and book.pop((B, "t1")) is None
    assert book.count("propose") == 0


def test_deadlines_skip_answered_and_re_expected_entries() -> None:
    book = _Awaited()
    book.add((A, "t1"), expect("s", 1.0))
    book.add((B, "t1"), expect("s", 2.0))
    book.add((C, "t1"), expect("s", math.inf))
    assert book.next_deadline() == 1.0
    book.pop((A, "t1"))
    assert book.next_deadline() == 2.0
    book.add((B, "t1"), expect("s", 7.0))  # moved: its 2.0 entry is stale
    assert book.next_deadline() == 7.0
    assert book.pop_due(6.9) == []
    assert [k for k, _ in book.pop_due(7.0)] == [(B, "t1")]
    assert book.next_deadline() == math.inf and bool(book)  # C waits until cancelled


def test_due_entries_come_earliest_then_oldest_first() -> None:
    book = _Awaited()
    for aid, deadline in ((C, 3.0), (A, 1.0), (B, 1.0)):
        book.add((aid, "t"), expect("s", deadline))
    assert [k[0] for k, _ in book.pop_due(10.0)] == [A, B, C]
    assert not book
