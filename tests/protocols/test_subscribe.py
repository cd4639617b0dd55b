"""FIPA-Subscribe over the in-memory transport on a virtual clock."""

from __future__ import annotations

import pytest

from agentrt import AID, ACLMessage, Agent, Container, Performative, VirtualClock
from agentrt.protocols import (
    ProtocolError,
    SubscriptionInitiator,
    SubscriptionResponder,
    SubscriptionResult,
)
from tests.protocols.helpers import Scripted, agent, aid, senders

P = Performative


def subscribe(*to: str, subject: str = "battery") -> ACLMessage:
    return ACLMessage(P.SUBSCRIBE, receivers=tuple(AID(n) for n in to), content=subject)


class Watcher(SubscriptionInitiator):
    """Keeps the content of every INFORM it is told about."""

    def __init__(self, msg: ACLMessage, *, timeout: float) -> None:
        super().__init__(msg, timeout=timeout)
        self.seen: list[str] = []

    async def on_inform(self, inform: ACLMessage) -> None:
        self.seen.append(str(inform.content))


class Publisher(SubscriptionResponder):
    """Records cancelled subscriptions."""

    def __init__(self) -> None:
        super().__init__()
        self.cancelled: list[ACLMessage] = []

    async def on_cancel(self, subscribe: ACLMessage) -> None:
        self.cancelled.append(subscribe)


async def watch_until_done(container: Container, watcher: Watcher) -> SubscriptionResult:
    return await watcher.start(await agent(container, "boss")).result()


async def publisher(container: Container, name: str = "robot") -> Publisher:
    return Publisher().start(await agent(container, name))


async def test_happy_path_informs_until_cancel(container: Container, clock: VirtualClock) -> None:
    robot = await publisher(container)
    boss = await agent(container, "boss")
    watch = Watcher(subscribe("robot"), timeout=2).start(boss)
    await clock.sleep(1.0)
    assert len(robot.subscriptions) == 1
    for level in ("0.9", "0.8", "0.7"):
        assert await robot.notify(level) == 1
    await clock.sleep(1.0)
    assert watch.seen == ["0.9", "0.8", "0.7"]
    await watch.cancel()
    result = await watch.result()
    assert senders(result.agreed) == ["robot"]
    assert [m.content for m in result.informs] == ["0.9", "0.8", "0.7"]
    assert result.cancelled == (aid("robot"),)
    assert len(robot.subscriptions) == 0 and [m.content for m in robot.cancelled] == ["battery"]
    assert result.late == result.unexpected == () and result.timed_out == ()
    await watch.cancel()  # idempotent once ended


@pytest.mark.parametrize("how", ["refuse", "not-understood", "raise", "wrong"])
async def test_refusals_and_broken_hooks_end_the_subscription(
    container: Container, how: str
) -> None:
    async def decide(msg: ACLMessage) -> ACLMessage:
        if how == "raise":
            raise KeyError("no such sensor")
        act = {"refuse": P.REFUSE, "not-understood": P.NOT_UNDERSTOOD, "wrong": P.PROPOSE}[how]
        return msg.create_reply(act, "no")

    robot = SubscriptionResponder(on_subscribe=decide).start(await agent(container, "robot"))
    result = (
        await Watcher(subscribe("robot"), timeout=2).start(await agent(container, "boss")).result()
    )
    field = {"refuse": result.refused, "not-understood": result.not_understood}
    got = field.get(how, result.failures)
    assert senders(got) == ["robot"]
    assert robot.subscriptions == () and result.informs == ()


async def test_a_silent_responder_times_out_and_the_subscription_ends(
    container: Container, clock: VirtualClock
) -> None:
    await agent(container, "mute")
    result = (
        await Watcher(subscribe("mute"), timeout=2).start(await agent(container, "boss")).result()
    )
    assert result.timed_out == (aid("mute"),)
    assert clock.now() == 2.0


async def test_two_concurrent_subscriptions_never_mix(
    container: Container, clock: VirtualClock
) -> None:
    robot = await publisher(container)
    boss = await agent(container, "boss")
    battery = Watcher(subscribe("robot"), timeout=2).start(boss)
    door = Watcher(subscribe("robot", subject="door"), timeout=2).start(boss)
    await clock.sleep(1.0)
    by_subject = {m.content: m for m in robot.subscriptions}
    await robot.notify("0.5", to=[by_subject["battery"]])
    await robot.notify("open", to=[by_subject["door"]])
    await clock.sleep(1.0)
    await battery.cancel()
    r1 = await battery.result()
    await robot.notify("closed")  # only door is still subscribed
    await clock.sleep(1.0)
    await door.cancel()
    r2 = await door.result()
    assert battery.seen == ["0.5"] and door.seen == ["open", "closed"]
    assert r1.conversation_id != r2.conversation_id
    assert {m.conversation_id for m in r1.informs} == {r1.conversation_id}
    assert r1.unexpected == r2.unexpected == ()


async def test_late_answers_and_informs_after_cancel_are_ignored_and_reported(
    container: Container, clock: VirtualClock
) -> None:
    robot = await publisher(container)

    async def slow_agree(peer: Scripted, msg: ACLMessage) -> None:
        if msg.performative is P.SUBSCRIBE:
            await peer.sleep(3.0)
            await peer.send(msg.create_reply(P.AGREE))

    (await agent(container, "slow")).add_behaviour(Scripted(slow_agree))
    reported: list[ACLMessage] = []

    class Watching(Watcher):
        async def on_late(self, msg: ACLMessage) -> None:
            reported.append(msg)

    watch = Watching(subscribe("robot", "slow"), timeout=1).start(await agent(container, "boss"))
    await clock.sleep(4.0)  # slow agreed at 3 s, after its 1 s deadline
    await watch.cancel()
    await robot.notify("in flight")  # sent before the CANCEL reaches the robot
    result = await watch.result()
    assert result.timed_out == (aid("slow"),)
    assert [(m.sender, m.performative) for m in result.late] == [
        (aid("slow"), P.AGREE),
        (aid("robot"), P.INFORM),
    ]
    assert reported == list(result.late) and result.informs == ()
    assert result.cancelled == (aid("robot"),)


async def test_an_unconfirmed_cancel_times_out_and_a_failure_ends_a_subscription(
    container: Container, clock: VirtualClock
) -> None:
    async def deaf_to_cancel(peer: Scripted, msg: ACLMessage) -> None:
        if msg.performative is P.SUBSCRIBE:
            await peer.send(msg.create_reply(P.AGREE))
            await peer.send(msg.create_reply(P.INFORM, "first"))

    async def fails_later(peer: Scripted, msg: ACLMessage) -> None:
        if msg.performative is P.SUBSCRIBE:
            await peer.send(msg.create_reply(P.AGREE))
            await peer.sleep(1.0)
            await peer.send(msg.create_reply(P.FAILURE, "sensor died"))

    (await agent(container, "deaf")).add_behaviour(Scripted(deaf_to_cancel))
    (await agent(container, "dying")).add_behaviour(Scripted(fails_later))
    watch = Watcher(subscribe("deaf", "dying"), timeout=2).start(await agent(container, "boss"))
    await clock.sleep(5.0)
    await watch.cancel()
    result = await watch.result()
    assert [m.content for m in result.failures] == ["sensor died"]
    assert result.cancelled == () and result.timed_out == (aid("deaf"),)
    assert clock.now() == 7.0  # cancelled at 5 s, plus the 2 s timeout for the confirmation


async def test_a_cancel_for_no_subscription_gets_failure(
    container: Container, clock: VirtualClock
) -> None:
    await publisher(container)
    heard: list[ACLMessage] = []

    async def keep(peer: Scripted, msg: ACLMessage) -> None:
        heard.append(msg)

    peer: Agent = await agent(container, "peer")
    peer.add_behaviour(Scripted(keep))
    stray = ACLMessage(
        P.CANCEL, receivers=(AID("robot"),), protocol="fipa-subscribe", conversation_id="none"
    )
    await peer.send(stray)
    await clock.sleep(1.0)
    assert [(m.performative, m.content) for m in heard] == [(P.FAILURE, "no such subscription")]


def test_bad_configuration_is_refused_with_a_reason() -> None:
    with pytest.raises(ProtocolError, match="expected subscribe"):
        SubscriptionInitiator(ACLMessage(P.REQUEST, receivers=(AID("a"),)), timeout=1)
    with pytest.raises(ProtocolError, match="no conversation waits forever"):
        SubscriptionInitiator(subscribe("a"))
