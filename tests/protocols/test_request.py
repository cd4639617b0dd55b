"""FIPA-Request and Request-When over the in-memory transport on a virtual clock."""

from __future__ import annotations

import asyncio

import pytest
from structlog.testing import capture_logs

from agentrt import AID, ACLMessage, Container, OneShotBehaviour, Performative, VirtualClock
from agentrt.protocols import (
    AchieveResult,
    ConversationFailedError,
    ProtocolError,
    RequestInitiator,
    RequestResponder,
    TimeBase,
)
from tests.protocols.conftest import EPOCH
from tests.protocols.helpers import Recorder, Scripted, agent, aid, senders

P = Performative


def request(*to: str, content: str = "open") -> ACLMessage:
    return ACLMessage(P.REQUEST, receivers=tuple(AID(n) for n in to), content=content)


async def inform_done(req: ACLMessage) -> ACLMessage:
    return req.create_reply(P.INFORM, f"done {req.content!s}")


async def agree(req: ACLMessage) -> ACLMessage:
    return req.create_reply(P.AGREE)


async def run(container: Container, initiator: RequestInitiator) -> AchieveResult:
    boss = await agent(container, "boss")
    return await initiator.start(boss).result()


async def test_happy_path_with_and_without_the_agree_step(
    container: Container, clock: VirtualClock
) -> None:
    RequestResponder(on_request=agree, on_result=inform_done).start(await agent(container, "a"))
    RequestResponder(on_result=inform_done).start(await agent(container, "b"))
    result = await run(container, RequestInitiator(request("a", "b"), timeout=5.0))
    assert senders(result.agreed) == ["a"]
    assert sorted(senders(result.informs)) == ["a", "b"]
    assert {m.content for m in result.informs} == {"done open"}
    assert result.refused == result.failures == result.not_understood == ()
    assert result.timed_out == ()
    assert result.late == result.unexpected == ()
    for msg in result.agreed + result.informs:
        assert msg.conversation_id == result.conversation_id
        assert msg.protocol == "fipa-request"
    assert clock.now() == 0.0  # nobody waited for a deadline


@pytest.mark.parametrize(
    ("first", "then", "field", "expected"),
    [
        (P.REFUSE, None, "refused", P.REFUSE),
        (P.NOT_UNDERSTOOD, None, "not_understood", P.NOT_UNDERSTOOD),
        (P.AGREE, P.FAILURE, "failures", P.FAILURE),
        (None, P.FAILURE, "failures", P.FAILURE),
    ],
)
async def test_refusal_and_failure_branches(
    container: Container,
    first: Performative | None,
    then: Performative | None,
    field: str,
    expected: Performative,
) -> None:
    async def on_request(req: ACLMessage) -> ACLMessage | None:
        return None if first is None else req.create_reply(first, "why")

    async def on_result(req: ACLMessage) -> ACLMessage:
        assert then is not None, "no result is asked for after a refusal"
        return req.create_reply(then, "broke")

    RequestResponder(on_request=on_request, on_result=on_result).start(await agent(container, "a"))
    result = await run(container, RequestInitiator(request("a"), timeout=5.0))
    got: tuple[ACLMessage, ...] = getattr(result, field)
    assert [m.performative for m in got] == [expected]
    assert result.informs == () and result.timed_out == ()


async def test_a_raising_or_wrong_hook_is_answered_with_failure_and_the_responder_goes_on(
    container: Container,
) -> None:
    calls: list[str] = []

    async def on_result(req: ACLMessage) -> ACLMessage:
        calls.append(str(req.content))
        if req.content == "explode":
            raise RuntimeError("gripper jammed")
        if req.content == "wrong":
            return req.create_reply(P.PROPOSE)
        return req.create_reply(P.INFORM, "ok")

    RequestResponder(on_result=on_result).start(await agent(container, "a"))
    boss = await agent(container, "boss")
    with capture_logs() as logs:
        explode = (
            await RequestInitiator(request("a", content="explode"), timeout=1).start(boss).result()
        )
        wrong = (
            await RequestInitiator(request("a", content="wrong"), timeout=1).start(boss).result()
        )
        fine = await RequestInitiator(request("a", content="fine"), timeout=1).start(boss).result()
    assert "gripper jammed" in str(explode.failures[0].content)
    assert "expected one of failure, inform, got propose" in str(wrong.failures[0].content)
    assert [m.content for m in fine.informs] == ["ok"]
    assert calls == ["explode", "wrong", "fine"]
    events = {e["event"] for e in logs}
    assert {"protocol hook raised", "protocol hook returned a wrong reply"} <= events


async def test_a_responder_that_never_answers_times_out_at_the_deadline(
    container: Container, clock: VirtualClock
) -> None:
    await agent(container, "mute")
    RequestResponder(on_result=inform_done).start(await agent(container, "a"))
    told: list[tuple[AID, ...]] = []

    class Watching(RequestInitiator):
        async def on_timeout(self, responders: tuple[AID, ...]) -> None:
            told.append(responders)

    result = await run(container, Watching(request("mute", "a"), timeout=3.0))
    assert result.timed_out == (aid("mute"),)
    assert told == [(aid("mute"),)]
    assert senders(result.informs) == ["a"]
    assert clock.now() == 3.0


async def test_a_result_that_misses_its_deadline_after_agree_times_out(
    container: Container, clock: VirtualClock
) -> None:
    async def slow(req: ACLMessage) -> ACLMessage:
        await clock.sleep(10.0)
        return req.create_reply(P.INFORM)

    RequestResponder(on_request=agree, on_result=slow).start(await agent(container, "a"))
    result = await run(container, RequestInitiator(request("a"), timeout=1.0, result_timeout=4.0))
    assert senders(result.agreed) == ["a"]
    assert result.timed_out == (aid("a"),)
    assert result.informs == ()
    assert clock.now() == 4.0


async def test_a_late_reply_is_ignored_and_reported(
    container: Container, clock: VirtualClock
) -> None:
    async def slow_agree(req: ACLMessage) -> ACLMessage:
        await clock.sleep(2.0)
        return req.create_reply(P.AGREE)

    async def slow_result(req: ACLMessage) -> ACLMessage:
        await clock.sleep(3.0)
        return req.create_reply(P.INFORM, "a done")

    RequestResponder(on_request=slow_agree, on_result=inform_done).start(
        await agent(container, "late")
    )
    RequestResponder(on_request=agree, on_result=slow_result).start(await agent(container, "a"))
    reported: list[ACLMessage] = []

    class Watching(RequestInitiator):
        async def on_late(self, msg: ACLMessage) -> None:
            reported.append(msg)

    with capture_logs() as logs:
        result = await run(container, Watching(request("late", "a"), timeout=1.0, result_timeout=5))
    assert result.timed_out == (aid("late"),)
    assert [(m.sender, m.performative) for m in result.late] == [
        (aid("late"), P.AGREE),
        (aid("late"), P.INFORM),
    ]
    assert list(result.late) == reported
    assert [m.content for m in result.informs] == ["a done"]
    assert result.unexpected == ()
    assert any(e["event"] == "late reply ignored" for e in logs)


async def test_two_concurrent_conversations_never_mix(
    container: Container, clock: VirtualClock
) -> None:
    async def echo_later(req: ACLMessage) -> ACLMessage:
        await clock.sleep(1.0 if req.content == "first" else 0.5)
        return req.create_reply(P.INFORM, f"re {req.content!s}")

    RequestResponder(on_request=agree, on_result=echo_later).start(await agent(container, "a"))
    boss = await agent(container, "boss")
    one = RequestInitiator(request("a", content="first"), timeout=5).start(boss)
    two = RequestInitiator(request("a", content="second"), timeout=5).start(boss)
    r1, r2 = await asyncio.gather(one.result(), two.result())
    assert r1.conversation_id != r2.conversation_id
    assert [m.content for m in r1.informs] == ["re first"]
    assert [m.content for m in r2.informs] == ["re second"]
    for result in (r1, r2):
        assert {m.conversation_id for m in result.agreed + result.informs} == {
            result.conversation_id
        }
        assert result.unexpected == result.late == ()


async def test_unexpected_and_out_of_sequence_messages_get_not_understood(
    container: Container, clock: VirtualClock
) -> None:
    async def confused(peer: Scripted, req: ACLMessage) -> None:
        if req.performative is P.REQUEST:
            await peer.send(req.create_reply(P.ACCEPT_PROPOSAL))  # not a REQUEST answer

    peer = Scripted(confused)
    (await agent(container, "odd")).add_behaviour(peer)
    stranger = await agent(container, "stranger")
    heard = Recorder()
    stranger.add_behaviour(heard)
    boss = await agent(container, "boss")
    seen: list[ACLMessage] = []

    class Watching(RequestInitiator):
        async def on_unexpected(self, msg: ACLMessage) -> None:
            seen.append(msg)

    initiator = Watching(request("odd"), timeout=2.0).start(boss)
    await clock.sleep(1.0)
    stray = ACLMessage(
        P.INFORM,
        receivers=(boss.aid,),
        conversation_id=initiator.conversation_id,
        in_reply_to="made-up",
    )
    await stranger.send(stray)
    result = await initiator.result()
    assert [m.performative for m in result.unexpected] == [P.ACCEPT_PROPOSAL, P.INFORM]
    assert list(result.unexpected) == seen
    assert result.timed_out == (aid("odd"),)  # an out-of-sequence reply is no answer
    answers = [m for m in peer.got if m.performative is P.NOT_UNDERSTOOD]
    assert len(answers) == 1 and "out of sequence" in str(answers[0].content)
    assert [m.performative for m in heard.got] == [P.NOT_UNDERSTOOD]
    assert heard.got[0].conversation_id == initiator.conversation_id


async def test_reply_by_is_written_from_the_timeout_and_read_as_the_deadline(
    container: Container, clock: VirtualClock, time_base: TimeBase
) -> None:
    mute = await agent(container, "mute")
    heard = Recorder()
    mute.add_behaviour(heard)
    boss = await agent(container, "boss")
    by_timeout = RequestInitiator(request("mute"), timeout=2.5, time_base=time_base).start(boss)
    deadline = time_base.to_datetime(7.0)
    explicit = request("mute").replace(reply_by=deadline)
    by_reply_by = RequestInitiator(explicit, time_base=time_base).start(boss)
    await by_timeout.result()
    assert clock.now() == 2.5
    await by_reply_by.result()
    assert clock.now() == 7.0
    assert [m.reply_by for m in heard.got] == [time_base.to_datetime(2.5), deadline]
    assert heard.got[0].reply_by is not None and heard.got[0].reply_by > EPOCH


async def test_an_unknown_receiver_is_a_failure_not_a_timeout(
    container: Container, clock: VirtualClock
) -> None:
    result = await run(container, RequestInitiator(request("ghost"), timeout=9.0))
    assert [m.sender for m in result.failures] == [AID("ams", "test")]
    assert result.timed_out == ()
    assert clock.now() == 0.0


async def test_request_when_informs_once_the_condition_holds(
    container: Container, clock: VirtualClock
) -> None:
    door_open = asyncio.Event()

    async def when_open(req: ACLMessage) -> ACLMessage:
        await door_open.wait()
        return req.create_reply(P.INFORM, f"entered at {clock.now()}")

    class OpenDoor(OneShotBehaviour):
        async def run(self) -> None:
            await self.sleep(4.0)
            door_open.set()

    a = await agent(container, "a")
    RequestResponder(on_request=agree, on_result=when_open).start(a)
    a.add_behaviour(OpenDoor())
    ask = ACLMessage(P.REQUEST_WHEN, receivers=(AID("a"),), content="enter when open")
    result = await run(container, RequestInitiator(ask, timeout=1.0, result_timeout=10.0))
    assert [m.content for m in result.informs] == ["entered at 4.0"]
    assert {m.protocol for m in result.agreed + result.informs} == {"fipa-request-when"}


def test_bad_configuration_is_refused_with_a_reason() -> None:
    with pytest.raises(ProtocolError, match="performative: expected one of request, request-when"):
        RequestInitiator(ACLMessage(P.INFORM, receivers=(AID("a"),)), timeout=1)
    with pytest.raises(ProtocolError, match="receivers"):
        RequestInitiator(ACLMessage(P.REQUEST), timeout=1)
    with pytest.raises(ProtocolError, match="no conversation waits forever"):
        RequestInitiator(request("a"))
    with pytest.raises(ProtocolError, match="on_result"):
        RequestResponder()


async def test_result_raises_when_the_conversation_could_not_end(
    container: Container, clock: VirtualClock
) -> None:
    boss = await agent(container, "boss")
    await agent(container, "mute")
    unrouted = RequestInitiator(request("mute"), timeout=1)
    boss.add_behaviour(unrouted)
    with pytest.raises(ConversationFailedError) as caught:
        await unrouted.result()
    assert isinstance(caught.value.__cause__, ProtocolError)
    killed = RequestInitiator(request("mute"), timeout=100).start(boss)
    await clock.sleep(1.0)
    killed.kill()
    with pytest.raises(ConversationFailedError, match="ended without a result"):
        await killed.result()


async def test_result_of_an_initiator_never_started_is_an_error_not_a_hang() -> None:
    with pytest.raises(ProtocolError, match="never started"):
        await RequestInitiator(request("a"), timeout=1).result()


@pytest.mark.parametrize("concurrent", [True, False])
async def test_a_waiting_request_when_holds_up_others_only_when_not_concurrent(
    container: Container, clock: VirtualClock, concurrent: bool
) -> None:
    door_open = asyncio.Event()

    async def when(req: ACLMessage) -> ACLMessage:
        if req.content == "door":
            await door_open.wait()
        return req.create_reply(P.INFORM, f"{req.content!s} at {clock.now()}")

    class OpenDoor(OneShotBehaviour):
        async def run(self) -> None:
            await self.sleep(5.0)
            door_open.set()

    a = await agent(container, "a")
    RequestResponder(on_request=agree, on_result=when, concurrent=concurrent).start(a)
    a.add_behaviour(OpenDoor())
    boss = await agent(container, "boss")

    def ask(what: str) -> RequestInitiator:
        msg = ACLMessage(P.REQUEST_WHEN, receivers=(AID("a"),), content=what)
        return RequestInitiator(msg, timeout=1.0, result_timeout=10.0).start(boss)

    door, light = ask("door"), ask("light")
    r_door, r_light = await asyncio.gather(door.result(), light.result())
    assert [m.content for m in r_door.informs] == ["door at 5.0"]
    if concurrent:
        assert [m.content for m in r_light.informs] == ["light at 0.0"]
    else:
        assert r_light.agreed == ()  # its AGREE waited behind the door, past the deadline
        assert r_light.timed_out == (aid("a"),)


async def test_an_agent_can_request_from_itself(container: Container) -> None:
    boss = await agent(container, "boss")
    RequestResponder(on_request=agree, on_result=inform_done).start(boss)
    result = await RequestInitiator(request("boss"), timeout=1).start(boss).result()
    assert senders(result.agreed) == ["boss"] and senders(result.informs) == ["boss"]
    assert result.unexpected == ()


async def test_an_unexpected_message_from_itself_gets_no_not_understood(
    container: Container, clock: VirtualClock
) -> None:
    boss = await agent(container, "boss")
    heard = Recorder()
    boss.add_behaviour(heard)
    await agent(container, "mute")
    initiator = RequestInitiator(request("mute"), timeout=2).start(boss)
    await boss.send(
        ACLMessage(
            P.INFORM,
            receivers=(boss.aid,),
            conversation_id=initiator.conversation_id,
            in_reply_to="nothing",
        )
    )
    result = await initiator.result()
    assert [m.performative for m in result.unexpected] == [P.INFORM]
    assert heard.got == []  # no NOT_UNDERSTOOD sent to itself
