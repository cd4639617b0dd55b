"""FIPA-Contract-Net and Iterated Contract-Net over the in-memory transport, virtual clock."""

from __future__ import annotations

import asyncio

import pytest

from agentrt import AID, ACLMessage, Agent, Container, Performative, VirtualClock
from agentrt.protocols import (
    Accept,
    ContractNetInitiator,
    ContractNetResponder,
    ContractNetResult,
    ConversationFailedError,
    Decision,
    Iterate,
    ProtocolError,
    Round,
    TimeBase,
)
from tests.protocols.helpers import Recorder, Scripted, agent, aid, senders

P = Performative


def cfp(*to: str, task: str = "haul") -> ACLMessage:
    return ACLMessage(P.CFP, receivers=tuple(AID(n) for n in to), content=task)


def price(msg: ACLMessage) -> float:
    assert isinstance(msg.content, str)
    return float(msg.content.split()[-1])


async def cheapest(round: Round) -> Decision:
    if not round.proposals:
        return Accept()
    return Accept([min(round.proposals, key=price)], content="go")


class Bidder(ContractNetResponder):
    """Bids ``base + len(task)``; records what it was told."""

    def __init__(self, base: float, *, delay: float = 0.0, work: float = 0.0) -> None:
        super().__init__()
        self.base, self.delay, self.work = base, delay, work
        self.rejected: list[ACLMessage] = []
        self.accepted: list[ACLMessage] = []

    async def handle_cfp(self, cfp: ACLMessage) -> ACLMessage:
        if self.delay:
            await self.sleep(self.delay)
        task = str(cfp.content)
        return cfp.create_reply(P.PROPOSE, f"{task} {self.base + len(task)}")

    async def handle_accept(self, accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
        if self.work:
            await self.sleep(self.work)
        self.accepted.append(accept)
        return accept.create_reply(P.INFORM, f"did {proposal.content!s}")

    async def handle_reject(self, reject: ACLMessage, proposal: ACLMessage) -> None:
        self.rejected.append(proposal)


async def bidders(container: Container, **bases: float) -> dict[str, Bidder]:
    out = {}
    for name, base in bases.items():
        out[name] = Bidder(base).start(await agent(container, name))
    return out


async def run(container: Container, initiator: ContractNetInitiator) -> ContractNetResult:
    return await initiator.start(await agent(container, "boss")).result()


async def test_happy_path_awards_the_cheapest_and_rejects_the_rest(
    container: Container, clock: VirtualClock
) -> None:
    bids = await bidders(container, a=3.0, b=1.0, c=2.0)
    result = await run(
        container, ContractNetInitiator(cfp("a", "b", "c"), timeout=5, decide=cheapest)
    )
    (round,) = result.rounds
    assert round.number == 1 and sorted(senders(round.proposals)) == ["a", "b", "c"]
    assert senders(result.accepted) == ["b"]
    assert sorted(senders(result.rejected)) == ["a", "c"]
    assert [m.content for m in result.informs] == ["did haul 5.0"]
    assert [m.content for m in bids["b"].accepted] == ["go"]
    assert [price(m) for m in bids["a"].rejected] == [7.0]
    assert all(b.open_proposals == 0 for b in bids.values())
    assert result.timed_out == () and result.late == () and result.unexpected == ()
    assert clock.now() == 0.0  # every answer came, so nobody waited for the deadline


async def test_refusals_and_not_understood_reach_decide(container: Container) -> None:
    async def refuse(msg: ACLMessage) -> ACLMessage:
        return msg.create_reply(P.REFUSE, "busy")

    async def puzzled(msg: ACLMessage) -> ACLMessage:
        return msg.create_reply(P.NOT_UNDERSTOOD, "what is haul")

    ContractNetResponder(on_cfp=refuse).start(await agent(container, "r"))
    ContractNetResponder(on_cfp=puzzled).start(await agent(container, "n"))
    seen: list[Round] = []

    async def record(round: Round) -> Decision:
        seen.append(round)
        return Accept()

    result = await run(container, ContractNetInitiator(cfp("r", "n"), timeout=5, decide=record))
    (round,) = seen
    assert round.proposals == ()
    assert senders(round.refusals) == ["r"] and senders(round.not_understood) == ["n"]
    assert result.rounds == (round,)
    assert result.accepted == result.informs == result.rejected == ()


@pytest.mark.parametrize("how", ["failure", "raise", "wrong"])
async def test_a_winner_that_fails_is_reported(container: Container, how: str) -> None:
    async def propose(msg: ACLMessage) -> ACLMessage:
        return msg.create_reply(P.PROPOSE, "haul 1")

    async def work(accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
        if how == "raise":
            raise RuntimeError("wheel fell off")
        return accept.create_reply(P.FAILURE if how == "failure" else P.AGREE, "broke")

    ContractNetResponder(on_cfp=propose, on_accept=work).start(await agent(container, "a"))
    result = await run(container, ContractNetInitiator(cfp("a"), timeout=5, decide=cheapest))
    assert senders(result.accepted) == ["a"]
    assert [m.performative for m in result.failures] == [P.FAILURE]
    expected = {"failure": "broke", "raise": "wheel fell off", "wrong": "got agree"}[how]
    assert expected in str(result.failures[0].content)
    assert result.informs == ()


async def test_a_broken_cfp_hook_is_a_failure_in_the_round(container: Container) -> None:
    async def wrong(msg: ACLMessage) -> ACLMessage:
        return msg.create_reply(P.INFORM, "I do not bid")

    ContractNetResponder(on_cfp=wrong).start(await agent(container, "a"))
    result = await run(container, ContractNetInitiator(cfp("a"), timeout=5, decide=cheapest))
    assert senders(result.rounds[0].failures) == ["a"]
    assert senders(result.failures) == ["a"]


async def test_silent_responders_time_out_at_the_proposal_deadline(
    container: Container, clock: VirtualClock
) -> None:
    await bidders(container, a=1.0)
    await agent(container, "mute")
    decided_at: list[float] = []

    async def decide(round: Round) -> Decision:
        decided_at.append(clock.now())
        assert round.timed_out == (aid("mute"),)
        return await cheapest(round)

    told: list[tuple[AID, ...]] = []

    class Watching(ContractNetInitiator):
        async def on_timeout(self, responders: tuple[AID, ...]) -> None:
            told.append(responders)  # no super() call needed

    result = await run(container, Watching(cfp("a", "mute"), timeout=2.0, decide=decide))
    assert decided_at == [2.0] and told == [(aid("mute"),)]
    assert result.timed_out == (aid("mute"),)
    assert senders(result.informs) == ["a"]


async def test_a_winner_that_never_informs_times_out(
    container: Container, clock: VirtualClock
) -> None:
    slow = Bidder(1.0, work=100.0).start(await agent(container, "a"))
    result = await run(
        container, ContractNetInitiator(cfp("a"), timeout=1, result_timeout=3, decide=cheapest)
    )
    assert senders(result.accepted) == ["a"] and slow.open_proposals == 0
    assert result.timed_out == (aid("a"),) and result.informs == ()
    assert clock.now() == 3.0


async def test_a_late_proposal_is_ignored_and_reported(
    container: Container, clock: VirtualClock
) -> None:
    Bidder(1.0, work=5.0).start(await agent(container, "winner"))
    Bidder(0.0, delay=2.0).start(await agent(container, "late"))
    reported: list[ACLMessage] = []

    class Watching(ContractNetInitiator):
        async def on_late(self, msg: ACLMessage) -> None:
            reported.append(msg)

    result = await run(
        container,
        Watching(cfp("winner", "late"), timeout=1, result_timeout=10, decide=cheapest),
    )
    assert result.rounds[0].timed_out == (aid("late"),)
    assert senders(result.accepted) == ["winner"]  # the cheaper late bid never counted
    assert [(m.sender, m.performative) for m in result.late] == [(aid("late"), P.PROPOSE)]
    assert reported == list(result.late)
    assert senders(result.informs) == ["winner"]


async def test_two_concurrent_contract_nets_never_mix(container: Container) -> None:
    await bidders(container, a=2.0, b=1.0)
    boss = await agent(container, "boss")
    short = ContractNetInitiator(cfp("a", "b", task="go"), timeout=5, decide=cheapest).start(boss)
    long = ContractNetInitiator(cfp("a", "b", task="survey"), timeout=5, decide=cheapest)
    long.start(boss)
    r1, r2 = await asyncio.gather(short.result(), long.result())
    assert r1.conversation_id != r2.conversation_id
    assert sorted(price(p) for p in r1.rounds[0].proposals) == [3.0, 4.0]
    assert sorted(price(p) for p in r2.rounds[0].proposals) == [7.0, 8.0]
    assert [m.content for m in r1.informs] == ["did go 3.0"]
    assert [m.content for m in r2.informs] == ["did survey 7.0"]
    for r in (r1, r2):
        every = r.rounds[0].proposals + r.informs
        assert {m.conversation_id for m in every} == {r.conversation_id}
        assert r.unexpected == r.late == ()


async def test_iterated_contract_net_narrows_and_revises(
    container: Container, clock: VirtualClock
) -> None:
    bids = await bidders(container, a=3.0, b=1.0, c=2.0)

    async def decide(round: Round) -> Decision:
        if round.number == 1:
            best_two = sorted(round.proposals, key=price)[:2]
            return Iterate(best_two, content="haul-far", timeout=4.0)
        return await cheapest(round)

    result = await run(
        container, ContractNetInitiator(cfp("a", "b", "c"), timeout=2, decide=decide, iterated=True)
    )
    first, second = result.rounds
    assert len(first.proposals) == 3
    assert sorted(senders(second.proposals)) == ["b", "c"]
    assert second.cfp.content == "haul-far" and second.cfp.receivers == (aid("b"), aid("c"))
    assert {first.cfp.protocol, second.cfp.protocol} == {"fipa-iterated-contract-net"}
    assert senders(result.accepted) == ["b"]
    assert [m.content for m in result.informs] == ["did haul-far 9.0"]
    assert sorted(senders(result.rejected)) == ["a", "c"]
    assert [m.content for m in bids["a"].rejected] == ["haul 7.0"]  # dropped after round 1
    assert [m.content for m in bids["c"].rejected] == ["haul-far 10.0"]
    assert all(b.open_proposals == 0 for b in bids.values())


@pytest.mark.parametrize("bad", ["iterate-not-allowed", "foreign-proposal", "not-a-decision"])
async def test_a_wrong_decision_ends_the_conversation_without_result(
    container: Container, bad: str
) -> None:
    await bidders(container, a=1.0)
    stranger = ACLMessage(P.PROPOSE, sender=aid("x"), content="x 0")

    async def decide(round: Round) -> Decision:
        if bad == "iterate-not-allowed":
            return Iterate(round.proposals)
        if bad == "foreign-proposal":
            return Accept([stranger])
        return "accept everything"  # type: ignore[return-value]

    initiator = ContractNetInitiator(cfp("a"), timeout=1, decide=decide)
    with pytest.raises(ConversationFailedError) as caught:
        await run(container, initiator)
    assert isinstance(caught.value.__cause__, ProtocolError)


async def test_responder_answers_strays_with_not_understood_and_forgets_old_proposals(
    container: Container, clock: VirtualClock
) -> None:
    responder = Bidder(1.0)
    responder.proposal_ttl = 10.0
    responder.start(await agent(container, "a"))
    heard: list[ACLMessage] = []

    async def keep(peer: Scripted, msg: ACLMessage) -> None:
        heard.append(msg)

    peer = await agent(container, "peer")
    peer.add_behaviour(Scripted(keep))
    ask = ACLMessage(
        P.CFP,
        receivers=(aid("a"),),
        content="haul",
        protocol="fipa-contract-net",
        conversation_id="c1",
        reply_with="t1",
    )
    await peer.send(ask)
    await clock.sleep(1.0)
    (proposal,) = heard
    assert proposal.performative is P.PROPOSE and responder.open_proposals == 1
    await peer.send(proposal.create_reply(P.ACCEPT_PROPOSAL).replace(in_reply_to="wrong"))
    await clock.sleep(20.0)  # past proposal_ttl: the proposal is forgotten
    assert responder.open_proposals == 0
    await peer.send(proposal.create_reply(P.ACCEPT_PROPOSAL))
    await clock.sleep(1.0)
    assert [m.performative for m in heard[1:]] == [P.NOT_UNDERSTOOD, P.NOT_UNDERSTOOD]
    assert responder.accepted == []


async def test_the_cfp_carries_reply_by_and_a_given_reply_by_sets_the_deadline(
    container: Container, clock: VirtualClock, time_base: TimeBase
) -> None:
    mute = await agent(container, "mute")
    heard = Recorder()
    mute.add_behaviour(heard)
    call = cfp("mute").replace(reply_by=time_base.to_datetime(6.0))
    result = await run(container, ContractNetInitiator(call, decide=cheapest, time_base=time_base))
    assert clock.now() == 6.0
    assert [m.reply_by for m in heard.got] == [time_base.to_datetime(6.0)]
    assert result.timed_out == (aid("mute"),)


def test_bad_configuration_is_refused_with_a_reason() -> None:
    with pytest.raises(ProtocolError, match="performative: expected cfp"):
        ContractNetInitiator(
            ACLMessage(P.PROPOSE, receivers=(AID("a"),)), timeout=1, decide=cheapest
        )
    with pytest.raises(ProtocolError, match="decide"):
        ContractNetInitiator(cfp("a"), timeout=1)
    with pytest.raises(ProtocolError, match="no conversation waits forever"):
        ContractNetInitiator(cfp("a"), decide=cheapest)
    with pytest.raises(ProtocolError, match="on_cfp"):
        ContractNetResponder()


async def test_a_responder_added_without_its_route_fails_loudly(container: Container) -> None:
    host: Agent = await agent(container, "a")
    responder = Bidder(1.0)
    host.add_behaviour(responder)
    await responder.wait_ended()
    assert isinstance(responder.error, ProtocolError)


async def test_an_agent_can_bid_in_its_own_contract_net(container: Container) -> None:
    await bidders(container, a=5.0)
    boss = await agent(container, "boss")
    own = Bidder(1.0).start(boss)
    initiator = ContractNetInitiator(cfp("a", "boss"), timeout=5, decide=cheapest)
    result = await initiator.start(boss).result()
    assert sorted(senders(result.rounds[0].proposals)) == ["a", "boss"]
    assert senders(result.accepted) == ["boss"] and senders(result.informs) == ["boss"]
    assert result.unexpected == () and result.timed_out == ()
    assert own.open_proposals == 0
