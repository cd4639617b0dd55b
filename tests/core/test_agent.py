"""Agents: lifecycle, messaging, routing, mailboxes, failure containment, suspension."""

from __future__ import annotations

import pytest
from structlog.testing import capture_logs

from agentrt import (
    AID,
    ACLMessage,
    Agent,
    AgentNameInUseError,
    AgentSetupError,
    AgentState,
    AgentStateError,
    Behaviour,
    Container,
    CyclicBehaviour,
    FailurePolicy,
    MessageTemplate,
    OneShotBehaviour,
    ParallelBehaviour,
    Performative,
    Service,
    TickerBehaviour,
)
from agentrt.transport import AMSEventKind
from tests.core.helpers import Call, Collector, Host


def inform(
    to: str, content: str = "", conversation_id: str | None = None, reply_with: str | None = None
) -> ACLMessage:
    return ACLMessage(
        Performative.INFORM,
        receivers=(AID(to),),
        content=content,
        conversation_id=conversation_id,
        reply_with=reply_with,
    )


def state(agent: Agent) -> AgentState:
    """The agent's state now (a call, so the type checker does not narrow it)."""
    return agent.state


async def test_lifecycle_setup_takedown_once_and_states(container: Container) -> None:
    agent = Host("a", Collector())
    assert state(agent) is AgentState.INITIATED
    assert str(agent.aid) == "a"
    await container.start(agent)
    assert agent.aid == AID("a", "test")
    assert agent.calls == ["setup"]
    await container.clock.sleep(1.0)
    assert state(agent) is AgentState.WAITING  # its only behaviour is blocked in receive
    assert dict(container.agents) == {"a": agent}
    await agent.delete()
    await agent.delete()
    assert state(agent) is AgentState.DELETED
    assert agent.calls == ["setup", "takedown"]
    assert dict(container.agents) == {}
    with pytest.raises(AgentStateError):
        agent.add_behaviour(Collector())
    with pytest.raises(AgentStateError):
        await container.start(agent)


async def test_delete_cancels_behaviours_cleanly_and_takedown_runs_once(
    container: Container,
) -> None:
    cleaned: list[str] = []

    class Blocked(CyclicBehaviour):
        async def run(self) -> None:
            try:
                await self.receive()
            finally:
                cleaned.append(self.name)

    class Ticking(TickerBehaviour):
        async def on_tick(self) -> None:
            pass

    agent = Host("a", Blocked(name="b1"), Blocked(name="b2"), Ticking(0.5))
    await container.start(agent)
    await container.clock.sleep(10.0)
    await agent.delete()
    assert sorted(cleaned) == ["b1", "b2"]
    assert agent.calls == ["setup", "takedown"]
    assert agent.behaviours == ()


async def test_a_behaviour_can_delete_its_own_agent(container: Container) -> None:
    async def quit(b: Behaviour) -> None:
        await b.agent.delete()

    agent = await container.start(Host("a", Call(quit), Collector()))
    await agent.wait_deleted()
    assert agent.calls == ["setup", "takedown"]
    await container.wait()


async def test_setup_failure_is_reported_and_frees_the_name(container: Container) -> None:
    class Broken(Agent):
        async def setup(self) -> None:
            raise RuntimeError("no config")

    with capture_logs() as logs, pytest.raises(AgentSetupError) as info:
        await container.start(Broken("x"))
    assert isinstance(info.value.__cause__, RuntimeError)
    assert any(e["event"] == "setup failed" for e in logs)
    await container.start(Host("x"))


async def test_a_live_name_is_refused(container: Container) -> None:
    await container.start(Host("dup"))
    with pytest.raises(AgentNameInUseError, match="dup@test"):
        await container.start(Host("dup"))


async def test_receive_blocks_until_a_message_and_times_out_only_when_asked(
    container: Container,
) -> None:
    results: list[tuple[str | None, float]] = []

    async def listen(b: Behaviour) -> None:
        assert b.receive_nowait() is None
        got = await b.receive(timeout=2.0)
        results.append((None if got is None else str(got.content), b.clock.now()))
        got = await b.receive()  # no timeout: waits however long it takes
        results.append((None if got is None else str(got.content), b.clock.now()))

    async def talk(b: Behaviour) -> None:
        await b.sleep(1000.0)
        await b.send(inform("listener", "late"))

    listener = Call(listen)
    await container.start(Host("listener", listener))
    await container.start(Host("talker", Call(talk)))
    await listener.wait_ended()
    assert results == [(None, 2.0), ("late", 1000.0)]


async def test_send_fills_sender_and_qualifies_bare_receivers(container: Container) -> None:
    sink = Collector()
    await container.start(Host("sink", sink))

    async def talk(b: Behaviour) -> None:
        await b.send(inform("sink", "hi"))

    await container.start(Host("talker", Call(talk)))
    await container.clock.sleep(1.0)
    assert [(m.sender, m.receivers, m.content) for m in sink.got] == [
        (AID("talker", "test"), (AID("sink", "test"),), "hi")
    ]


async def test_send_keeps_a_given_sender_and_qualifies_only_bare_receivers(
    container: Container,
) -> None:
    sinks = [Collector(), Collector()]
    await container.start(Host("sink1", sinks[0]))
    await container.start(Host("sink2", sinks[1]))
    on_behalf = AID("boss", "test")

    async def talk(b: Behaviour) -> None:
        to = (AID("sink1", "test"), AID("sink2"))
        await b.send(ACLMessage(Performative.INFORM, sender=on_behalf, receivers=to))
        await b.send(ACLMessage(Performative.INFORM, receivers=(AID("sink1", "test"),)))

    await container.start(Host("talker", Call(talk)))
    await container.clock.sleep(1.0)
    both = (AID("sink1", "test"), AID("sink2", "test"))
    assert [(m.sender, m.receivers) for m in sinks[0].got] == [
        (on_behalf, both),
        (AID("talker", "test"), (AID("sink1", "test"),)),
    ]
    assert [(m.sender, m.receivers) for m in sinks[1].got] == [(on_behalf, both)]


async def test_a_message_to_nobody_comes_back_as_failure(container: Container) -> None:
    replies: list[ACLMessage] = []

    async def talk(b: Behaviour) -> None:
        await b.send(inform("ghost", "x", conversation_id="c9", reply_with="r1"))
        got = await b.receive()
        assert got is not None
        replies.append(got)

    talker = Call(talk)
    await container.start(Host("talker", talker))
    await talker.wait_ended()
    (failure,) = replies
    assert failure.performative is Performative.FAILURE
    assert failure.sender == AID("ams", "test")
    assert (failure.conversation_id, failure.in_reply_to) == ("c9", "r1")
    assert "ghost@test" in str(failure.content)


async def test_messages_are_routed_by_template_and_unmatched_ones_kept(
    container: Container,
) -> None:
    proposals, any_c1, default = Collector("p"), Collector("c1"), Collector("default")
    agent = Agent("hub")
    await container.start(agent)
    agent.add_behaviour(proposals, MessageTemplate(performative=Performative.PROPOSE))
    agent.add_behaviour(any_c1, MessageTemplate(conversation_id="c1"))

    async def talk(b: Behaviour) -> None:
        for perf, conv in [
            (Performative.PROPOSE, "c1"),
            (Performative.INFORM, "c1"),
            (Performative.INFORM, "c2"),
            (Performative.PROPOSE, "c3"),
            (Performative.REFUSE, "c4"),
        ]:
            await b.send(ACLMessage(perf, receivers=(AID("hub"),), conversation_id=conv))

    talker = Call(talk)
    await container.start(Host("talker", talker))
    await talker.wait_ended()
    await container.clock.sleep(1.0)
    assert [m.conversation_id for m in proposals.got] == ["c1", "c3"]
    assert [m.conversation_id for m in any_c1.got] == ["c1", "c1"]
    assert agent.mailbox_statistics().queued == 2  # c2 and c4 are kept, not dropped
    refusals = Collector("refusals")
    agent.add_behaviour(refusals, MessageTemplate(performative=Performative.REFUSE))
    agent.add_behaviour(default)
    await container.clock.sleep(1.0)
    assert [m.conversation_id for m in refusals.got] == ["c4"]
    assert [m.conversation_id for m in default.got] == ["c2"]
    assert proposals.template is not None and default.template is None


async def test_mailbox_is_bounded_and_drops_the_oldest(container: Container) -> None:
    agent = Agent("small", mailbox_size=3)
    await container.start(agent)

    async def flood(b: Behaviour) -> None:
        for i in range(5):
            await b.send(inform("small", str(i)))

    flooder = Call(flood)
    with capture_logs() as logs:
        await container.start(Host("flooder", flooder))
        await flooder.wait_ended()
    stats = agent.mailbox_statistics()
    assert (stats.capacity, stats.queued, stats.received, stats.dropped) == (3, 3, 5, 2)
    assert sum(e["event"].startswith("mailbox full") for e in logs) == 2
    reader = Collector()
    agent.add_behaviour(reader)
    await container.clock.sleep(1.0)
    assert [m.content for m in reader.got] == ["2", "3", "4"]


class Boom(CyclicBehaviour):
    def __init__(self, policy: FailurePolicy, fail_times: int = 1_000) -> None:
        super().__init__(on_failure=policy, max_restarts=2)
        self.starts = 0
        self.fail_times = fail_times

    async def on_start(self) -> None:
        self.starts += 1

    async def run(self) -> None:
        await self.sleep(1.0)
        if self.starts <= self.fail_times:
            raise ValueError(f"boom {self.starts}")
        self.kill()


class Healthy(TickerBehaviour):
    async def on_tick(self) -> None:
        if self.ticks == 5:
            self.kill()


async def test_a_raising_behaviour_is_contained_beside_a_healthy_one(
    container: Container,
) -> None:
    boom, healthy = Boom(FailurePolicy.RECORD), Healthy(1.0)
    agent = Host("a", boom, healthy)
    with capture_logs() as logs:
        await container.start(agent)
        await healthy.wait_ended()
    assert healthy.ticks == 5 and healthy.error is None
    assert isinstance(boom.error, ValueError) and boom.exit_code == Behaviour.FAILED
    assert boom.starts == 1
    (failure,) = [e for e in logs if e["event"] == "behaviour failed"]
    assert failure["behaviour"] == "Boom" and isinstance(failure["exc_info"], ValueError)
    assert state(agent) is not AgentState.DELETED


async def test_restart_policy_restarts_within_its_budget(container: Container) -> None:
    recovers = Boom(FailurePolicy.RESTART, fail_times=2)
    gives_up = Boom(FailurePolicy.RESTART)
    await container.start(Host("a", recovers, gives_up))
    await recovers.wait_ended()
    await gives_up.wait_ended()
    assert (recovers.starts, recovers.restarts, recovers.error) == (3, 2, None)
    assert (gives_up.starts, gives_up.restarts) == (3, 2)
    assert gives_up.exit_code == Behaviour.FAILED


async def test_stop_agent_policy_deletes_the_agent(container: Container) -> None:
    agent = await container.start(Host("a", Boom(FailurePolicy.STOP_AGENT), Collector()))
    await agent.wait_deleted()
    assert agent.calls == ["setup", "takedown"]
    assert container.clock.now() == 1.0


async def test_suspend_runs_no_behaviours_keeps_messages_and_resume_delivers_them(
    container: Container,
) -> None:
    ticks: list[float] = []

    class Tick(TickerBehaviour):
        async def on_tick(self) -> None:
            ticks.append(self.clock.now())

    sink = Collector()
    agent = await container.start(Host("sink", sink, Tick(1.0)))
    events = await agent.ams.subscribe()
    await container.clock.sleep(1.5)
    agent.suspend()
    assert state(agent) is AgentState.SUSPENDED

    async def talk(b: Behaviour) -> None:
        for i in range(3):
            await b.send(inform("sink", str(i)))

    talker = Call(talk)
    await container.start(Host("talker", talker))
    await talker.wait_ended()
    await container.clock.sleep(5.0)
    assert sink.got == [] and ticks == [1.0]
    assert agent.mailbox_statistics().queued == 3
    (entry,) = await agent.ams.search(aid="sink")
    assert entry.state is AgentState.SUSPENDED
    agent.resume()
    await container.clock.sleep(0.25)
    assert [m.content for m in sink.got] == ["0", "1", "2"]
    assert ticks == [1.0, 6.5]  # the late tick runs at resume; missed ones are skipped
    await container.clock.sleep(1.0)
    assert ticks == [1.0, 6.5, 7.0]
    seen = []
    while (event := events.receive_nowait()) is not None:
        seen.append((event.kind, event.entry.aid.name, event.entry.state))
    assert [e for e in seen if e[1] == "sink"] == [
        (AMSEventKind.STATE_CHANGED, "sink", AgentState.SUSPENDED),
        (AMSEventKind.STATE_CHANGED, "sink", AgentState.ACTIVE),
    ]
    assert [e[0] for e in seen if e[1] == "talker"] == [AMSEventKind.JOINED]
    await events.aclose()


async def test_remove_behaviour_stops_it_and_keeps_its_unread_messages(
    container: Container,
) -> None:
    agent = await container.start(Agent("a"))
    routed = Collector()
    agent.add_behaviour(routed, MessageTemplate(performative=Performative.INFORM))
    agent.suspend()
    await agent.send(inform("a", "kept"))
    agent.remove_behaviour(routed)
    agent.resume()
    await routed.wait_ended()
    assert routed.got == [] and agent.mailbox_statistics().queued == 1
    later = Collector()
    agent.add_behaviour(later)
    await container.clock.sleep(1.0)
    assert [m.content for m in later.got] == ["kept"]


async def test_white_and_yellow_pages_facades(container: Container) -> None:
    class Mover(Agent):
        async def setup(self) -> None:
            await self.df.register(
                Service(type="transport", name="truck", properties={"size": "big"})
            )

    finder = await container.start(Agent("finder"))
    new = await finder.df.subscribe(type="transport")
    mover = await container.start(Mover("mover"))
    assert [e.aid for e in await finder.df.search(type="transport", size="big")] == [mover.aid]
    assert await finder.df.search(type="transport", size="small") == []
    arrived = new.receive_nowait()
    assert arrived is not None and arrived.service.name == "truck"
    assert {e.aid.name for e in await finder.ams.search()} == {"finder", "mover"}
    assert [e.container for e in await finder.ams.search(aid=mover.aid)] == [container.name]
    await mover.delete()
    assert await finder.df.search() == []
    assert [e.aid.name for e in await finder.ams.search()] == ["finder"]
    await new.aclose()


async def test_using_an_agent_before_it_starts_is_an_error() -> None:
    agent = Agent("idle")
    with pytest.raises(AgentStateError, match="not started"):
        await agent.send(inform("x"))
    with pytest.raises(AgentStateError):
        agent.suspend()
    with pytest.raises(AgentStateError, match="not added"):
        OneShotBehaviour().agent  # noqa: B018
    await agent.delete()
    assert state(agent) is AgentState.DELETED


async def test_sending_without_receivers_is_an_error(container: Container) -> None:
    agent = await container.start(Agent("a"))
    with pytest.raises(ValueError, match="no receivers"):
        await agent.send(ACLMessage(Performative.INFORM))


async def test_delete_from_setup_ends_the_agent_after_setup(container: Container) -> None:
    class Leaves(Host):
        async def setup(self) -> None:
            await super().setup()
            await self.delete()

    agent = await container.start(Leaves("a", Collector()))
    await agent.wait_deleted()
    assert agent.calls == ["setup", "takedown"]
    assert "a" not in container.agents


async def test_a_timed_out_receive_returns_only_after_resume(container: Container) -> None:
    stamps: list[float] = []

    async def listen(b: Behaviour) -> None:
        await b.receive(timeout=1.0)
        stamps.append(b.clock.now())

    listener = Call(listen)
    agent = await container.start(Host("a", listener))
    agent.suspend()
    await container.clock.sleep(5.0)
    assert stamps == []
    agent.resume()
    await listener.wait_ended()
    assert stamps == [5.0]


async def test_a_stuck_takedown_is_cut_short_at_its_deadline(container: Container) -> None:
    class Stuck(Agent):
        takedown_timeout = 3.0

        async def takedown(self) -> None:
            await self.clock.sleep(1e9)

    agent = await container.start(Stuck("stuck"))
    with capture_logs() as logs:
        await agent.delete()
    assert container.clock.now() == 3.0
    assert [e["event"] for e in logs] == ["takedown timed out"]
    assert state(agent) is AgentState.DELETED


async def test_receive_with_a_template_takes_the_first_match_and_leaves_the_rest_in_order(
    container: Container,
) -> None:
    got: list[str] = []

    async def listen(b: Behaviour) -> None:
        await b.sleep(1.0)  # the three messages are all queued by now
        wanted = MessageTemplate(conversation_id="b")
        first = await b.receive(template=wanted)
        assert first is not None
        got.append(str(first.content))
        while (rest := b.receive_nowait()) is not None:
            got.append(str(rest.content))

    async def talk(b: Behaviour) -> None:
        for conversation, content in (("a", "a1"), ("b", "b1"), ("a", "a2")):
            await b.send(inform("listener", content, conversation_id=conversation))

    listener = Call(listen)
    await container.start(Host("listener", listener))
    await container.start(Host("talker", Call(talk)))
    await listener.wait_ended()
    assert got == ["b1", "a1", "a2"]


async def test_receive_with_a_template_waits_past_other_messages_and_times_out(
    container: Container,
) -> None:
    results: list[tuple[str | None, float]] = []

    async def listen(b: Behaviour) -> None:
        wanted = MessageTemplate(performative=Performative.AGREE)
        got = await b.receive(timeout=5.0, template=wanted)  # only INFORMs come by 5 s
        results.append((None if got is None else str(got.content), b.clock.now()))
        got = await b.receive(template=wanted)
        results.append((None if got is None else str(got.content), b.clock.now()))
        got = await b.receive()
        results.append((None if got is None else str(got.content), b.clock.now()))

    async def talk(b: Behaviour) -> None:
        await b.sleep(1.0)
        await b.send(inform("listener", "not this"))
        await b.sleep(9.0)
        agree = ACLMessage(Performative.AGREE, receivers=(AID("listener"),), content="yes")
        await b.send(agree)

    listener = Call(listen)
    await container.start(Host("listener", listener))
    await container.start(Host("talker", Call(talk)))
    await listener.wait_ended()
    assert results == [(None, 5.0), ("yes", 10.0), ("not this", 10.0)]


async def test_sub_behaviours_waiting_with_different_templates_each_get_theirs(
    container: Container,
) -> None:
    got: dict[str, str] = {}

    def waiting_for(conversation: str) -> Call:
        async def wait(b: Behaviour) -> None:
            msg = await b.receive(template=MessageTemplate(conversation_id=conversation))
            assert msg is not None
            got[conversation] = str(msg.content)

        return Call(wait)

    both = ParallelBehaviour()
    for conversation in ("x", "y"):
        both.add_sub_behaviour(waiting_for(conversation))

    async def talk(b: Behaviour) -> None:
        await b.sleep(1.0)  # both are waiting: the first arrival is for the second waiter
        await b.send(inform("listener", "for y", conversation_id="y"))
        await b.send(inform("listener", "for x", conversation_id="x"))

    await container.start(Host("listener", both))
    await container.start(Host("talker", Call(talk)))
    await both.wait_ended()
    assert got == {"x": "for x", "y": "for y"}


async def test_receive_with_a_template_waits_while_suspended(container: Container) -> None:
    stamps: list[float] = []

    async def listen(b: Behaviour) -> None:
        msg = await b.receive(template=MessageTemplate(conversation_id="c"))
        assert msg is not None
        stamps.append(b.clock.now())

    listener = Call(listen)
    agent = await container.start(Host("a", listener))
    agent.suspend()
    await container.start(Host("talker", Call(lambda b: b.send(inform("a", conversation_id="c")))))
    await container.clock.sleep(5.0)
    assert stamps == []
    agent.resume()
    await listener.wait_ended()
    assert stamps == [5.0]


async def test_ams_wait_joined_returns_once_every_named_agent_is_live(
    container: Container,
) -> None:
    seen: list[tuple[list[str], float]] = []

    async def wait(b: Behaviour) -> None:
        await b.agent.ams.wait_joined("early", "late")
        names = sorted(e.aid.name for e in await b.agent.ams.search())
        seen.append((names, b.clock.now()))

    async def start_late(b: Behaviour) -> None:
        await b.sleep(3.0)
        await container.start(Host("late"))

    await container.start(Host("early"))
    waiter = Call(wait)
    await container.start(Host("waiter", waiter))
    await container.start(Host("starter", Call(start_late)))
    await waiter.wait_ended()
    assert seen == [(["early", "late", "starter", "waiter"], 3.0)]
