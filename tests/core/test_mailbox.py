"""The mailbox on its own: routing, keeping, claiming, overflow and suspension."""

from __future__ import annotations

import asyncio
from collections.abc import Iterable

import pytest

from agentrt import AID, ACLMessage, MessageTemplate, Performative
from agentrt.mailbox import Mailbox


def msg(perf: Performative, n: int) -> ACLMessage:
    return ACLMessage(perf, sender=AID("s", "p"), content=str(n))


def contents(items: Iterable[ACLMessage]) -> list[str]:
    return [str(m.content) for m in items]


def test_routes_fan_out_and_unmatched_messages_are_kept() -> None:
    box = Mailbox(10)
    informs = box.add_route(MessageTemplate(performative=Performative.INFORM))
    ones = box.add_route(MessageTemplate(content="1"))
    for n, perf in enumerate([Performative.INFORM, Performative.INFORM, Performative.CFP]):
        box.deliver(msg(perf, n))
    assert contents(informs.items) == ["0", "1"]
    assert contents(ones.items) == ["1"]
    assert contents(box.kept.items) == ["2"]
    assert box.statistics().queued == 4 and box.statistics().received == 3


def test_a_later_route_claims_kept_messages_in_order() -> None:
    box = Mailbox(10)
    for n in range(4):
        box.deliver(msg(Performative.CFP if n % 2 else Performative.INFORM, n))
    cfps = box.add_route(MessageTemplate(performative=Performative.CFP))
    assert contents(cfps.items) == ["1", "3"]
    assert contents(box.kept.items) == ["0", "2"]
    box.remove_route(cfps)
    assert contents(box.kept.items) == ["0", "2", "1", "3"]


def test_overflow_drops_the_oldest_and_counts_it() -> None:
    dropped: list[ACLMessage] = []
    box = Mailbox(2, on_drop=dropped.append)
    for n in range(5):
        box.deliver(msg(Performative.INFORM, n))
    assert contents(box.kept.items) == ["3", "4"]
    assert contents(dropped) == ["0", "1", "2"]
    stats = box.statistics()
    assert (stats.capacity, stats.queued, stats.received, stats.dropped) == (2, 2, 5, 3)
    with pytest.raises(ValueError, match="capacity"):
        Mailbox(0)


async def test_suspension_queues_without_waking_and_resume_wakes() -> None:
    box = Mailbox(10)
    waiter = box.add_waiter(box.kept)
    box.suspend()
    box.deliver(msg(Performative.INFORM, 0))
    await asyncio.sleep(0)
    assert not waiter.done()
    assert box.receive_nowait(box.kept) is None
    box.resume()
    assert waiter.done()
    received = box.receive_nowait(box.kept)
    assert received is not None and received.content == "0"


async def test_a_woken_waiter_that_gives_up_passes_the_message_on() -> None:
    box = Mailbox(10)
    first, second = box.add_waiter(box.kept), box.add_waiter(box.kept)
    box.deliver(msg(Performative.INFORM, 0))
    assert first.done() and not second.done()
    box.discard_waiter(box.kept, first)  # e.g. its receive was cancelled
    assert second.done()


def test_a_raising_template_counts_as_no_match_and_is_reported() -> None:
    errors: list[tuple[MessageTemplate, Exception]] = []
    box = Mailbox(10, on_template_error=lambda t, e: errors.append((t, e)))
    broken = box.add_route(MessageTemplate.custom(lambda m: 1 / 0 > 0, "broken"))
    box.deliver(msg(Performative.INFORM, 0))
    assert list(broken.items) == [] and contents(box.kept.items) == ["0"]
    ((template, error),) = errors
    assert repr(template) == "custom(broken)" and isinstance(error, ZeroDivisionError)
