"""FIPA-Propose over the in-memory transport on a virtual clock."""

from __future__ import annotations

import asyncio

import pytest

from agentrt import AID, ACLMessage, Container, Performative, VirtualClock
from agentrt.protocols import ProposeInitiator, ProposeResponder, ProposeResult, ProtocolError
from tests.protocols.helpers import agent, aid, senders

P = Performative


def proposal(*to: str, content: str = "meet at 3,4") -> ACLMessage:
    return ACLMessage(P.PROPOSE, receivers=tuple(AID(n) for n in to), content=content)


async def accept_near(p: ACLMessage) -> ACLMessage:
    if "far" in str(p.content):
        return p.create_reply(P.REJECT_PROPOSAL, "too far")
    return p.create_reply(P.ACCEPT_PROPOSAL, p.content)


async def propose(container: Container, initiator: ProposeInitiator) -> ProposeResult:
    return await initiator.start(await agent(container, "boss")).result()


async def test_happy_path_and_rejection(container: Container) -> None:
    ProposeResponder(on_proposal=accept_near).start(await agent(container, "a"))
    ProposeResponder(on_proposal=accept_near).start(await agent(container, "b"))
    near = await propose(container, ProposeInitiator(proposal("a", "b"), timeout=1))
    assert sorted(senders(near.accepted)) == ["a", "b"]
    assert {m.content for m in near.accepted} == {"meet at 3,4"}
    boss = await agent(container, "boss2")
    far = await ProposeInitiator(proposal("a", content="meet far"), timeout=1).start(boss).result()
    assert [m.content for m in far.rejected] == ["too far"] and far.accepted == ()


@pytest.mark.parametrize("how", ["not-understood", "raise", "wrong"])
async def test_not_understood_and_broken_responders(container: Container, how: str) -> None:
    async def odd(p: ACLMessage) -> ACLMessage:
        if how == "raise":
            raise ValueError("cannot parse")
        return p.create_reply(P.NOT_UNDERSTOOD if how == "not-understood" else P.INFORM)

    ProposeResponder(on_proposal=odd).start(await agent(container, "a"))
    result = await propose(container, ProposeInitiator(proposal("a"), timeout=1))
    if how == "not-understood":
        assert senders(result.not_understood) == ["a"]
    else:
        assert senders(result.failures) == ["a"]
    assert result.timed_out == ()


async def test_silence_times_out_and_late_answers_are_ignored_and_reported_while_lingering(
    container: Container, clock: VirtualClock
) -> None:
    async def after(delay: float, p: ACLMessage) -> ACLMessage:
        await clock.sleep(delay)
        return await accept_near(p)

    async def after_2s(p: ACLMessage) -> ACLMessage:
        return await after(2.0, p)

    async def after_9s(p: ACLMessage) -> ACLMessage:
        return await after(9.0, p)

    ProposeResponder(on_proposal=after_2s).start(await agent(container, "late"))
    ProposeResponder(on_proposal=after_9s).start(await agent(container, "too-late"))
    await agent(container, "mute")
    reported: list[ACLMessage] = []

    class Watching(ProposeInitiator):
        async def on_late(self, msg: ACLMessage) -> None:
            reported.append(msg)

    ask = Watching(proposal("late", "too-late", "mute"), timeout=1, linger=4)
    result = await propose(container, ask)
    assert result.timed_out == (aid("late"), aid("too-late"), aid("mute"))
    assert result.accepted == ()
    assert [(m.sender, m.performative) for m in result.late] == [(aid("late"), P.ACCEPT_PROPOSAL)]
    assert reported == list(result.late)
    assert clock.now() == 5.0  # the deadline (1 s) plus linger (4 s)


async def test_no_lingering_when_everybody_answered(
    container: Container, clock: VirtualClock
) -> None:
    ProposeResponder(on_proposal=accept_near).start(await agent(container, "a"))
    result = await propose(container, ProposeInitiator(proposal("a"), timeout=1, linger=100))
    assert senders(result.accepted) == ["a"]
    assert clock.now() == 0.0


async def test_two_concurrent_proposals_never_mix(container: Container) -> None:
    ProposeResponder(on_proposal=accept_near).start(await agent(container, "a"))
    boss = await agent(container, "boss")
    near = ProposeInitiator(proposal("a"), timeout=1).start(boss)
    far = ProposeInitiator(proposal("a", content="meet far"), timeout=1).start(boss)
    r1, r2 = await asyncio.gather(near.result(), far.result())
    assert senders(r1.accepted) == ["a"] and r1.rejected == ()
    assert senders(r2.rejected) == ["a"] and r2.accepted == ()


def test_bad_configuration_is_refused_with_a_reason() -> None:
    with pytest.raises(ProtocolError, match="expected propose"):
        ProposeInitiator(ACLMessage(P.CFP, receivers=(AID("a"),)), timeout=1)
    with pytest.raises(ProtocolError, match="no conversation waits forever"):
        ProposeInitiator(proposal("a"))
    with pytest.raises(ProtocolError, match="linger: expected seconds >= 0"):
        ProposeInitiator(proposal("a"), timeout=1, linger=-1)
    with pytest.raises(ProtocolError, match="on_proposal"):
        ProposeResponder()
