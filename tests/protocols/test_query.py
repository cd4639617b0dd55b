"""FIPA-Query (query-if, query-ref) over the in-memory transport on a virtual clock."""

from __future__ import annotations

import asyncio

import pytest

from agentrt import AID, ACLMessage, Container, Performative, VirtualClock
from agentrt.protocols import (
    AchieveResult,
    ProtocolError,
    QueryInitiator,
    QueryResponder,
    RequestInitiator,
)
from tests.protocols.helpers import agent, aid, senders

P = Performative

FACTS = {"battery": "0.8", "door": "open"}


def query(act: Performative, *to: str, about: str = "battery") -> ACLMessage:
    return ACLMessage(act, receivers=tuple(AID(n) for n in to), content=about)


async def answer(q: ACLMessage) -> ACLMessage:
    key = str(q.content)
    if key not in FACTS:
        return q.create_reply(P.FAILURE, f"unknown {key}")
    if q.performative is P.QUERY_IF:
        return q.create_reply(P.INFORM_IF, "true")
    return q.create_reply(P.INFORM_REF, FACTS[key])


async def ask(container: Container, q: QueryInitiator) -> AchieveResult:
    return await q.start(await agent(container, "boss")).result()


@pytest.mark.parametrize(
    ("act", "expected"), [(P.QUERY_REF, (P.INFORM_REF, "0.8")), (P.QUERY_IF, (P.INFORM_IF, "true"))]
)
async def test_happy_path(
    container: Container, act: Performative, expected: tuple[Performative, str]
) -> None:
    QueryResponder(on_result=answer).start(await agent(container, "robot"))
    result = await ask(container, QueryInitiator(query(act, "robot"), timeout=2))
    assert [(m.performative, m.content) for m in result.informs] == [expected]
    assert {m.protocol for m in result.informs} == {"fipa-query"}


async def test_plain_inform_is_an_answer_too(container: Container) -> None:
    async def plain(q: ACLMessage) -> ACLMessage:
        return q.create_reply(P.INFORM, "((= (battery) 0.8))")

    QueryResponder(on_result=plain).start(await agent(container, "robot"))
    result = await ask(container, QueryInitiator(query(P.QUERY_REF, "robot"), timeout=2))
    assert [m.performative for m in result.informs] == [P.INFORM]


async def test_refuse_failure_and_a_silent_responder(
    container: Container, clock: VirtualClock
) -> None:
    async def private(q: ACLMessage) -> ACLMessage | None:
        return q.create_reply(P.REFUSE, "private") if q.content == "door" else None

    QueryResponder(on_request=private, on_result=answer).start(await agent(container, "robot"))
    await agent(container, "mute")
    refused = await ask(
        container, QueryInitiator(query(P.QUERY_REF, "robot", about="door"), timeout=1)
    )
    assert [m.content for m in refused.refused] == ["private"]
    boss = await agent(container, "boss2")
    failed = (
        await QueryInitiator(query(P.QUERY_REF, "robot", "mute", about="x"), timeout=3)
        .start(boss)
        .result()
    )
    assert [m.content for m in failed.failures] == ["unknown x"]
    assert failed.timed_out == (aid("mute"),)
    assert clock.now() == 3.0


@pytest.mark.parametrize(
    ("first", "then", "expected"),
    [
        (P.NOT_UNDERSTOOD, None, "not_understood"),
        (P.AGREE, P.FAILURE, "failures"),
        (P.AGREE, P.INFORM_IF, "informs"),
    ],
)
async def test_every_answer_branch_lands_in_its_field(
    container: Container, first: Performative, then: Performative | None, expected: str
) -> None:
    async def on_request(q: ACLMessage) -> ACLMessage:
        return q.create_reply(first)

    async def on_result(q: ACLMessage) -> ACLMessage:
        assert then is not None
        return q.create_reply(then, "false")

    QueryResponder(on_request=on_request, on_result=on_result).start(await agent(container, "r"))
    result = await ask(container, QueryInitiator(query(P.QUERY_IF, "r"), timeout=1))
    fields = ("refused", "not_understood", "informs", "failures")
    counts = {f: len(getattr(result, f)) for f in fields}
    assert counts == {f: int(f == expected) for f in fields}
    assert len(result.agreed) == int(first is P.AGREE)


async def test_a_late_answer_is_ignored_and_reported(
    container: Container, clock: VirtualClock
) -> None:
    async def after_2s(q: ACLMessage) -> ACLMessage:
        await clock.sleep(2.0)
        return await answer(q)

    async def after_4s(q: ACLMessage) -> ACLMessage:
        await clock.sleep(4.0)
        return await answer(q)

    async def agree(q: ACLMessage) -> ACLMessage:
        return q.create_reply(P.AGREE)

    QueryResponder(on_result=after_2s).start(await agent(container, "late"))
    QueryResponder(on_request=agree, on_result=after_4s).start(await agent(container, "ok"))
    q = QueryInitiator(query(P.QUERY_REF, "late", "ok"), timeout=1, result_timeout=10)
    result = await ask(container, q)
    assert result.timed_out == (aid("late"),)
    assert [(m.sender, m.performative) for m in result.late] == [(aid("late"), P.INFORM_REF)]
    assert senders(result.informs) == ["ok"]
    assert clock.now() == 4.0  # the answer of "ok", not a deadline, ended it


async def test_two_concurrent_queries_never_mix(container: Container) -> None:
    QueryResponder(on_result=answer).start(await agent(container, "robot"))
    boss = await agent(container, "boss")
    battery = QueryInitiator(query(P.QUERY_REF, "robot"), timeout=2).start(boss)
    door = QueryInitiator(query(P.QUERY_REF, "robot", about="door"), timeout=2).start(boss)
    r1, r2 = await asyncio.gather(battery.result(), door.result())
    assert [m.content for m in r1.informs] == ["0.8"]
    assert [m.content for m in r2.informs] == ["open"]
    assert r1.informs[0].conversation_id == r1.conversation_id != r2.conversation_id


async def test_a_request_sent_to_a_query_responder_is_not_its_business(
    container: Container,
) -> None:
    QueryResponder(on_result=answer).start(await agent(container, "robot"))
    wrong = ACLMessage(P.REQUEST, receivers=(AID("robot"),), content="battery")
    boss = await agent(container, "boss")
    result = await RequestInitiator(wrong, timeout=1).start(boss).result()
    assert result.informs == () and result.timed_out == (aid("robot"),)


def test_bad_configuration_is_refused_with_a_reason() -> None:
    with pytest.raises(ProtocolError, match="expected one of query-if, query-ref"):
        QueryInitiator(ACLMessage(P.REQUEST, receivers=(AID("a"),)), timeout=1)
    with pytest.raises(ProtocolError, match="on_result"):
        QueryResponder()
