"""Every behaviour kind, with periods and wake-ups checked on a virtual clock."""

from __future__ import annotations

import asyncio
from collections.abc import Callable

import pytest

from agentrt import (
    AID,
    WHEN_ALL,
    WHEN_ANY,
    ACLMessage,
    Agent,
    AgentState,
    Behaviour,
    Container,
    CyclicBehaviour,
    FSMBehaviour,
    FSMError,
    OneShotBehaviour,
    ParallelBehaviour,
    Performative,
    SequentialBehaviour,
    TickerBehaviour,
    VirtualClock,
    WakerBehaviour,
    _supervisor,
)
from tests.core.helpers import Call, Host


class Recorder(OneShotBehaviour):
    """Sleeps ``delay``, records (name, time), ends with ``code``."""

    def __init__(self, log: list[tuple[str, float]], name: str, delay: float = 0.0, code: int = 0):
        super().__init__(name=name)
        self.log, self.delay, self.code = log, delay, code
        self.ended = False

    async def run(self) -> None:
        await self.sleep(self.delay)
        self.log.append((self.name, self.clock.now()))
        self.exit_code = self.code

    async def on_end(self) -> None:
        self.ended = True


async def test_one_shot_runs_hooks_in_order_once(container: Container) -> None:
    calls: list[str] = []

    class Once(OneShotBehaviour):
        async def on_start(self) -> None:
            calls.append("start")

        async def run(self) -> None:
            calls.append("run")

        async def on_end(self) -> None:
            calls.append("end")

    once = Once()
    await container.start(Host("a", once))
    await once.wait_ended()
    assert calls == ["start", "run", "end"]
    assert once.done and once.exit_code == 0


async def test_cyclic_repeats_until_it_kills_itself_with_an_exit_code(
    container: Container,
) -> None:
    class Count(CyclicBehaviour):
        rounds = 0

        async def run(self) -> None:
            self.rounds += 1
            if self.rounds == 5:
                self.kill(exit_code=7)

    count = Count()
    await container.start(Host("a", count))
    await count.wait_ended()
    assert (count.rounds, count.exit_code) == (5, 7)


async def test_a_busy_cyclic_behaviour_cannot_starve_another(container: Container) -> None:
    class Spin(CyclicBehaviour):
        async def run(self) -> None:  # never awaits anything
            pass

    log: list[tuple[str, float]] = []
    other = Recorder(log, "other")
    spin = Spin()
    await container.start(Host("a", spin, other))
    await other.wait_ended()
    assert log == [("other", 0.0)]
    spin.kill()
    await spin.wait_ended()


async def test_ticker_ticks_every_period_on_the_virtual_clock() -> None:
    clock = VirtualClock()
    ticks: list[float] = []

    class Tick(TickerBehaviour):
        async def on_tick(self) -> None:
            ticks.append(self.clock.now())

    tick = Tick(2.0)
    async with Container(clock=clock) as container:
        await container.start(Host("a", tick))
        await clock.advance(7.0)
        assert ticks == [2.0, 4.0, 6.0]
        await clock.advance(1.0)
        assert ticks == [2.0, 4.0, 6.0, 8.0]
        assert tick.ticks == 4
        tick.kill()
        await tick.wait_ended()
        await clock.advance(10.0)
    assert ticks == [2.0, 4.0, 6.0, 8.0]


async def test_ticker_start_at_and_overrunning_ticks_skip_missed_times() -> None:
    clock = VirtualClock(start=100.0)
    ticks: list[float] = []

    class Slow(TickerBehaviour):
        async def on_tick(self) -> None:
            ticks.append(self.clock.now())
            if len(ticks) == 2:
                await self.sleep(3.5)  # overruns ticks due at 102 and 103

    async with Container(clock=clock) as container:
        await container.start(Host("a", Slow(1.0, start_at=100.5)))
        await clock.advance(6.0)
    assert ticks == [100.5, 101.5, 105.5]


async def test_waker_wakes_once_after_delay_or_at_a_time(clock: VirtualClock) -> None:
    woke: list[tuple[str, float]] = []

    class Wake(WakerBehaviour):
        async def on_wake(self) -> None:
            woke.append((self.name, self.clock.now()))

    later = Wake(delay=2.5, name="delay")
    at = Wake(at=1.25, name="at")
    async with Container(clock=clock) as container:
        await container.start(Host("a", later, at))
        await later.wait_ended()
        await at.wait_ended()
    assert woke == [("at", 1.25), ("delay", 2.5)]
    assert later.woke_at == 2.5


def test_waker_needs_exactly_one_of_delay_and_at() -> None:
    with pytest.raises(ValueError, match="exactly one"):
        WakerBehaviour()
    with pytest.raises(ValueError, match="exactly one"):
        WakerBehaviour(1.0, at=2.0)
    with pytest.raises(ValueError, match="period"):
        TickerBehaviour(0.0)


def _fsm(log: list[tuple[str, float]], codes: dict[str, int]) -> FSMBehaviour:
    fsm = FSMBehaviour(name="order")
    fsm.register_state("ask", Recorder(log, "ask", 1.0, codes.get("ask", 0)), initial=True)
    fsm.register_state("haggle", Recorder(log, "haggle", 1.0, codes.get("haggle", 0)))
    fsm.register_state("buy", Recorder(log, "buy", 1.0, 10), final=True)
    fsm.register_state("leave", Recorder(log, "leave", 1.0, 20), final=True)
    fsm.register_transition("ask", "buy", 0)
    fsm.register_transition("ask", "haggle", 1)
    fsm.register_transition("haggle", "ask", 0)
    fsm.register_default_transition("haggle", "leave")
    return fsm


@pytest.mark.parametrize(
    ("codes", "path", "exit_code"),
    [
        ({"ask": 0}, ["ask", "buy"], 10),
        ({"ask": 1, "haggle": 5}, ["ask", "haggle", "leave"], 20),
    ],
)
async def test_fsm_follows_exit_codes_and_default_transitions(
    container: Container, codes: dict[str, int], path: list[str], exit_code: int
) -> None:
    log: list[tuple[str, float]] = []
    fsm = _fsm(log, codes)
    await container.start(Host("a", fsm))
    await fsm.wait_ended()
    assert fsm.path == path
    assert [name for name, _ in log] == path
    assert [t for _, t in log] == [float(i + 1) for i in range(len(path))]
    assert fsm.exit_code == exit_code


async def test_fsm_reenters_a_state_with_its_behaviour_reset(container: Container) -> None:
    rounds: list[int] = []

    class Haggle(OneShotBehaviour):
        async def run(self) -> None:
            rounds.append(len(rounds))
            self.exit_code = 1 if len(rounds) < 3 else 0

    class Done(OneShotBehaviour):
        async def run(self) -> None:
            pass

    fsm = FSMBehaviour()
    fsm.register_state("haggle", Haggle(), initial=True)
    fsm.register_state("done", Done(), final=True)
    fsm.register_transition("haggle", "haggle", 1)
    fsm.register_transition("haggle", "done", 0)
    await container.start(Host("a", fsm))
    await fsm.wait_ended()
    assert fsm.path == ["haggle", "haggle", "haggle", "done"]
    assert 'digraph "FSMBehaviour"' in fsm.to_dot() and '"haggle" -> "haggle"' in fsm.to_dot()


def _broken(kind: str) -> FSMBehaviour:
    log: list[tuple[str, float]] = []
    fsm = FSMBehaviour()
    fsm.register_state("a", Recorder(log, "a"), initial=kind != "no-initial")
    fsm.register_state("b", Recorder(log, "b"), final=kind != "no-final")
    if kind == "two-initial":
        fsm.register_state("c", Recorder(log, "c"), initial=True)
    if kind == "unknown-state":
        fsm.register_transition("a", "nowhere", 0)
    elif kind == "dead-end":
        fsm.register_state("c", Recorder(log, "c"))
        fsm.register_transition("a", "c", 0)
        fsm.register_transition("a", "b", 1)
    elif kind == "unreachable":
        fsm.register_state("c", Recorder(log, "c"), final=True)
        fsm.register_transition("a", "b", 0)
    else:
        fsm.register_transition("a", "b", 0)
    return fsm


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        ("no-initial", "exactly one initial state"),
        ("two-initial", "exactly one initial state"),
        ("no-final", "at least one final state"),
        ("unknown-state", "no state 'nowhere'"),
        ("dead-end", "non-final state 'c' has no transition out"),
        ("unreachable", "['c'] are unreachable"),
    ],
)
async def test_fsm_is_validated_when_it_starts(
    container: Container, kind: str, message: str
) -> None:
    fsm = _broken(kind)
    with pytest.raises(FSMError, match=message.replace("[", r"\[").replace("]", r"\]")):
        fsm.validate()
    await container.start(Host("a", fsm))
    await fsm.wait_ended()
    assert isinstance(fsm.error, FSMError)
    assert fsm.exit_code == Behaviour.FAILED


async def test_fsm_without_a_transition_for_the_exit_code_fails(container: Container) -> None:
    log: list[tuple[str, float]] = []
    fsm = FSMBehaviour()
    fsm.register_state("a", Recorder(log, "a", code=3), initial=True)
    fsm.register_state("b", Recorder(log, "b"), final=True)
    fsm.register_transition("a", "b", 0)
    await container.start(Host("x", fsm))
    await fsm.wait_ended()
    assert isinstance(fsm.error, FSMError) and "ended with 3" in str(fsm.error)


def test_fsm_refuses_duplicate_registrations() -> None:
    fsm = FSMBehaviour()
    fsm.register_state("a", OneShotBehaviour())
    with pytest.raises(FSMError, match="twice"):
        fsm.register_state("a", OneShotBehaviour())
    fsm.register_transition("a", "b", 0)
    with pytest.raises(FSMError, match="two transitions"):
        fsm.register_transition("a", "c", 0)


async def test_sequential_runs_children_in_order(container: Container) -> None:
    log: list[tuple[str, float]] = []
    seq = SequentialBehaviour()
    for name, delay, code in [("one", 1.0, 0), ("two", 2.0, 0), ("three", 0.5, 4)]:
        seq.add_sub_behaviour(Recorder(log, name, delay, code))
    await container.start(Host("a", seq))
    await seq.wait_ended()
    assert log == [("one", 1.0), ("two", 3.0), ("three", 3.5)]
    assert seq.exit_code == 4


async def test_parallel_when_all_waits_for_every_child(container: Container) -> None:
    log: list[tuple[str, float]] = []
    par = ParallelBehaviour(when=WHEN_ALL)
    kids = [Recorder(log, n, d) for n, d in [("slow", 3.0), ("fast", 1.0), ("mid", 2.0)]]
    for kid in kids:
        par.add_sub_behaviour(kid)
    after = Recorder(log, "after")
    seq = SequentialBehaviour()
    seq.add_sub_behaviour(par)
    seq.add_sub_behaviour(after)
    await container.start(Host("a", seq))
    await seq.wait_ended()
    assert log == [("fast", 1.0), ("mid", 2.0), ("slow", 3.0), ("after", 3.0)]
    assert all(k.ended for k in kids)
    assert par.exit_code == 0


async def test_parallel_when_any_ends_with_the_first_and_kills_the_rest(
    container: Container,
) -> None:
    log: list[tuple[str, float]] = []
    par = ParallelBehaviour(when=WHEN_ANY)
    slow, fast = Recorder(log, "slow", 5.0), Recorder(log, "fast", 1.0, code=3)
    par.add_sub_behaviour(slow)
    par.add_sub_behaviour(fast)
    await container.start(Host("a", par))
    await par.wait_ended()
    assert log == [("fast", 1.0)]
    assert par.first_ended is fast and par.exit_code == 3
    assert slow.done and slow.ended  # killed: on_end ran, run never finished
    assert container.clock.now() == 1.0


async def test_kill_from_outside_interrupts_a_blocking_receive(container: Container) -> None:
    class Waits(CyclicBehaviour):
        ended = False

        async def run(self) -> None:
            await self.receive()

        async def on_end(self) -> None:
            self.ended = True

    waits = Waits()
    agent = await container.start(Host("a", waits))
    await container.clock.sleep(100.0)
    assert not waits.done
    waits.kill(exit_code=9)
    await waits.wait_ended()
    assert waits.ended and waits.exit_code == 9
    assert waits not in agent.behaviours


async def test_parallel_when_all_reports_a_failed_child(container: Container) -> None:
    class Fails(OneShotBehaviour):
        async def run(self) -> None:
            raise RuntimeError("child broke")

    log: list[tuple[str, float]] = []
    par = ParallelBehaviour(when=WHEN_ALL)
    ok = Recorder(log, "ok", 2.0)
    par.add_sub_behaviour(Fails())
    par.add_sub_behaviour(ok)
    await container.start(Host("a", par))
    await par.wait_ended()
    assert log == [("ok", 2.0)] and ok.error is None
    assert par.exit_code == Behaviour.FAILED and par.error is None


async def test_an_agent_is_waiting_only_when_every_parallel_child_is_blocked(
    container: Container,
) -> None:
    class Listen(CyclicBehaviour):
        async def run(self) -> None:
            await self.receive()

    gate = asyncio.Event()

    class Busy(OneShotBehaviour):
        async def run(self) -> None:
            await gate.wait()  # not a receive or a clock sleep: the agent is working

    par = ParallelBehaviour(when=WHEN_ALL)
    par.add_sub_behaviour(Listen())
    busy = Busy()
    par.add_sub_behaviour(busy)
    agent = await container.start(Host("a", par))
    await container.clock.sleep(1.0)
    states = [agent.state]
    gate.set()
    await busy.wait_ended()
    await container.clock.sleep(1.0)
    states.append(agent.state)
    assert states == [AgentState.ACTIVE, AgentState.WAITING]


class _PassEcho(CyclicBehaviour):
    """Records the event-loop pass (from ``passes()``) at which each step starts and ends."""

    def __init__(self, passes: Callable[[], int]) -> None:
        super().__init__()
        self.passes = passes
        self.entered: list[int] = []
        self.got: list[int] = []
        self.waiting = asyncio.Event()
        self.fifth_step = asyncio.Event()

    async def run(self) -> None:
        self.entered.append(self.passes())
        self.waiting.set()
        if len(self.entered) == 5:
            self.fifth_step.set()
        await self.receive()
        self.got.append(self.passes())


async def _run_pass_echo() -> _PassEcho:
    """Two messages one at a time, then a burst of two; the echo's record of passes."""
    passes = 0

    async def count_passes() -> None:  # one increment per pass of the event loop
        nonlocal passes
        while True:
            passes += 1
            await asyncio.sleep(0)

    echo = _PassEcho(lambda: passes)

    async def drive(b: Behaviour) -> None:
        for content in ("a", "b"):  # one at a time: each receive waits
            await echo.waiting.wait()
            echo.waiting.clear()
            await b.send(ACLMessage(Performative.INFORM, receivers=(AID("echo"),), content=content))
        await echo.waiting.wait()
        for content in ("c", "d"):  # a burst: the second receive does not wait
            await b.send(ACLMessage(Performative.INFORM, receivers=(AID("echo"),), content=content))

    ticker = asyncio.ensure_future(count_passes())
    try:
        async with Container(clock=VirtualClock()) as container:
            await container.start(Host("echo", echo))
            await container.start(Host("driver", Call(drive)))
            await echo.fifth_step.wait()
    finally:
        ticker.cancel()
    # Every receive that waited let the loop run ...
    assert all(got > entered for entered, got in zip(echo.entered[:3], echo.got[:3], strict=True))
    # ... so the next step follows in the same pass,
    assert echo.entered[1] == echo.got[0] and echo.entered[2] == echo.got[1]
    assert echo.entered[3] == echo.got[2]
    # ... and the step whose message was already queued did not wait either.
    assert echo.got[3] == echo.entered[3]
    return echo


async def test_with_no_step_slice_a_step_that_did_not_wait_yields_before_the_next(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(_supervisor, "STEP_SLICE_S", 0.0)
    echo = await _run_pass_echo()
    assert echo.entered[4] > echo.got[3]


async def test_within_its_step_slice_a_burst_of_queued_messages_is_taken_in_one_pass(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(_supervisor, "STEP_SLICE_S", 3600.0)
    echo = await _run_pass_echo()
    assert echo.entered[4] == echo.got[3]


async def test_a_flood_of_queued_messages_does_not_starve_another_behaviour() -> None:
    """At the default slice, a behaviour draining a full mailbox still lets others run."""
    total = 20_000
    seen_by_other: list[int] = []
    order: list[int] = []

    class Drain(CyclicBehaviour):
        async def run(self) -> None:
            msg = await self.receive()
            assert msg is not None
            order.append(int(str(msg.content)))
            if len(order) == total:
                self.kill()

    class Watch(CyclicBehaviour):
        async def run(self) -> None:  # never waits: runs whenever the loop lets it
            seen_by_other.append(len(order))
            if len(order) == total:
                self.kill()

    class Flooded(Agent):
        async def setup(self) -> None:
            self.add_behaviour(drain)
            self.add_behaviour(watch)

    async def flood(b: Behaviour) -> None:
        for i in range(total):
            await b.send(
                ACLMessage(Performative.INFORM, receivers=(AID("flooded"),), content=str(i))
            )

    drain, watch = Drain(), Watch()
    async with Container(clock=VirtualClock()) as container:
        agent = await container.start(Flooded("flooded", mailbox_size=total))
        agent.suspend()  # the flood queues up: one burst on resume
        sender = Call(flood)
        await container.start(Host("sender", sender))
        await sender.wait_ended()
        assert agent.mailbox_statistics().queued == total
        agent.resume()
        await drain.wait_ended()
        await watch.wait_ended()
    assert order == list(range(total))  # per-sender order kept
    during = [n for n in seen_by_other if 0 < n < total]
    assert during, "the other behaviour never ran while the flood was drained"
