"""The world's run loop over a fake port, driven by a virtual clock (no sleeping)."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agentrt.acl import codec
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.clock import VirtualClock
from world import MoveTo, Scenario, decode_percept, encode_action, load_recording, replay
from world.actions import Ready, encode_command
from world.perspective import Percept
from world.server import RunOptions, RunSummary, WorldRunner, decode_clock
from world.zenoh_world import decode_acl


@dataclass
class FakePort:
    percepts: dict[str, asyncio.Queue[Percept]] = field(default_factory=dict)
    delivered: list[tuple[str, bytes]] = field(default_factory=list)
    arrived: asyncio.Event = field(default_factory=asyncio.Event)
    ticks: list[tuple[int, float]] = field(default_factory=list)

    def percept(self, agent: str, payload: bytes) -> None:
        percept = decode_percept(payload)
        assert percept.agent == agent
        self.queue(agent).put_nowait(percept)

    def queue(self, agent: str) -> asyncio.Queue[Percept]:
        return self.percepts.setdefault(agent, asyncio.Queue())

    def deliver(self, receiver: str, payload: bytes) -> None:
        self.delivered.append((receiver, payload))
        self.arrived.set()

    def clock(self, payload: bytes) -> None:
        self.ticks.append(decode_clock(payload))


def _cfp(sender: str, receiver: str, n: int) -> bytes:
    msg = ACLMessage(
        Performative.CFP,
        sender=AID(sender, "demo"),
        receivers=(AID(receiver, "demo"),),
        content=f"cfp {n}",
    )
    return codec.dumps(msg)


async def _next(port: FakePort, agent: str) -> Percept:
    return await port.queue(agent).get()


async def test_messages_arrive_only_in_range_and_the_run_replays(
    two_agents: Scenario, two_agents_text: str, tmp_path: Path
) -> None:
    port = FakePort()
    clock = VirtualClock(autojump=True)
    record = tmp_path / "run.jsonl"
    runner = WorldRunner(
        two_agents,
        scenario_text=two_agents_text,
        port=port,
        clock=clock,
        decode_message=decode_acl,
        options=RunOptions(speed=1.0, record=record),
    )
    summary: RunSummary | None = None

    async def drive() -> None:
        first = await _next(port, "commAgent")
        assert first.position == (60.0, 200.0) and first.agents == ()
        runner.outgoing("commAgent", _cfp("commAgent", "recAgent", 1))  # 680 m > 300 m
        runner.command("commAgent", encode_action(MoveTo((500.0, 200.0))))
        while (await _next(port, "commAgent")).position[0] < 460.0:
            pass
        assert port.delivered == []
        runner.outgoing("commAgent", _cfp("commAgent", "recAgent", 2))  # now 280 m
        runner.outgoing("recAgent", _cfp("commAgent", "recAgent", 3))  # spoofed sender
        runner.outgoing("commAgent", b"not an ACL message")
        runner.command("commAgent", b'{"type": "fly"}')  # logged and dropped
        runner.command("nobody", encode_action(MoveTo((0.0, 0.0))))  # no such body
        await port.arrived.wait()
        runner.command("recAgent", encode_action(MoveTo((400.0, 200.0))))
        runner.command("commAgent", encode_action(MoveTo((400.0, 200.0))))

    async def run() -> None:
        nonlocal summary
        summary = await runner.run()

    async with asyncio.TaskGroup() as group:
        group.create_task(run())
        group.create_task(drive())
    assert summary is not None and summary.goal_met
    assert [codec.loads(p).content for _, p in port.delivered] == ["cfp 2"]
    assert [r for r, _ in port.delivered] == ["recAgent"]
    assert summary.messages == {"out_of_range": 1, "delivered": 1}
    # The clock ticks once per step, in step order, at step * dt.
    steps = [s for s, _ in port.ticks]
    assert steps == list(range(1, summary.steps + 1))
    assert port.ticks[-1][1] == summary.steps * two_agents.world.dt
    # The recording replays the live run exactly.
    recording = load_recording(record)
    assert [m.outcome.value for m in recording.messages] == ["out_of_range", "delivered"]
    assert recording.summary["goal_met"] is True
    replayed = list(replay(recording))
    assert np.array_equal(replayed[-1].positions, recording.frames[-1].positions)
    assert np.allclose(
        recording.frames[-1].positions,
        [summary.positions["commAgent"], summary.positions["recAgent"]],
    )


async def test_percepts_follow_the_sensor_rate(two_agents: Scenario, two_agents_text: str) -> None:
    port = FakePort()
    runner = WorldRunner(
        two_agents,
        scenario_text=two_agents_text,
        port=port,
        clock=VirtualClock(autojump=True),
        decode_message=decode_acl,
        options=RunOptions(speed=0),
    )

    async def drive() -> None:
        seen = [await _next(port, "recAgent") for _ in range(5)]
        # 20 Hz sensors at dt 0.02 s: a percept every 2.5 steps, rounded to 2.
        assert [p.step for p in seen] == [0, 2, 4, 6, 8]
        runner.stop()

    async with asyncio.TaskGroup() as group:
        result = group.create_task(runner.run())
        group.create_task(drive())
    assert result.result().stopped and not result.result().goal_met


async def test_step_synchronous_mode_waits_for_ready(
    two_agents: Scenario, two_agents_text: str
) -> None:
    port = FakePort()
    runner = WorldRunner(
        two_agents,
        scenario_text=two_agents_text,
        port=port,
        clock=VirtualClock(autojump=True),
        decode_message=decode_acl,
        options=RunOptions(speed=0, sync=True, think_time=30.0),
    )
    cycles: list[int] = []

    async def agent(name: str) -> None:
        for _ in range(4):
            percept = await _next(port, name)
            if name == "commAgent":
                cycles.append(percept.step)
                # The world does not step past this percept until both are ready.
                assert runner.physics.steps == percept.step
            runner.command(name, encode_command(Ready(percept.step)))

    async def both() -> None:
        async with asyncio.TaskGroup() as inner:
            inner.create_task(agent("commAgent"))
            inner.create_task(agent("recAgent"))
        runner.stop()

    async with asyncio.TaskGroup() as group:
        group.create_task(runner.run())
        group.create_task(both())
    assert cycles == [0, 2, 4, 6]


async def _scripted_run(text: str, seed: int, record: Path, *, threaded: bool = False) -> None:
    from agentrt.clock import RealClock
    from world import parse_scenario

    scenario = parse_scenario(text)
    port = FakePort()
    runner = WorldRunner(
        scenario,
        scenario_text=text,
        port=port,
        clock=RealClock() if threaded else VirtualClock(autojump=True),
        decode_message=decode_acl,
        options=RunOptions(
            speed=0.0 if threaded else 1.0, seed=seed, record=record, step_in_thread=threaded
        ),
    )

    async def drive() -> None:
        for n in range(40):
            percept = await _next(port, "commAgent")
            runner.outgoing("commAgent", _cfp("commAgent", "recAgent", n))
            target = (400.0 + 3 * n, 200.0 + (n % 5)) if n % 2 else (380.0, 210.0 - n)
            runner.command("commAgent", encode_action(MoveTo(target)))
            runner.command("recAgent", encode_action(MoveTo((percept.position[0], 190.0))))
        runner.stop()

    async with asyncio.TaskGroup() as group:
        group.create_task(runner.run())
        group.create_task(drive())


async def test_same_seed_and_inputs_give_the_same_run(two_agents_text: str, tmp_path: Path) -> None:
    text = two_agents_text.replace("comm_radius = 300", "comm_radius = 2000") + (
        "\n[comms]\nloss = 0.5\n"
    )
    runs = []
    for k, seed in enumerate((5, 5, 6)):
        path = tmp_path / f"run{k}.jsonl"
        await _scripted_run(text, seed, path)
        runs.append(load_recording(path))
    first, again, other = runs
    assert len(first.frames) == len(again.frames) > 40
    for a, b in zip(first.frames, again.frames, strict=True):
        assert np.array_equal(a.positions, b.positions)
    assert first.inputs == again.inputs
    outcomes = [[m.outcome for m in r.messages] for r in runs]
    assert outcomes[0] == outcomes[1] != outcomes[2]
    assert len(set(outcomes[0])) == 2  # some lost, some delivered


async def test_stepping_in_a_thread_changes_nothing(two_agents_text: str, tmp_path: Path) -> None:
    await _scripted_run(two_agents_text, 1, tmp_path / "inline.jsonl")
    await _scripted_run(two_agents_text, 1, tmp_path / "thread.jsonl", threaded=True)
    inline, threaded = (load_recording(tmp_path / n) for n in ("inline.jsonl", "thread.jsonl"))
    assert inline.inputs == threaded.inputs
    assert len(inline.frames) == len(threaded.frames)
    assert np.array_equal(inline.frames[-1].positions, threaded.frames[-1].positions)


async def test_forged_percepts_are_never_relayed(
    two_agents: Scenario, two_agents_text: str
) -> None:
    from world.server import PERCEPT_ONTOLOGY

    port = FakePort()
    runner = WorldRunner(
        two_agents.model_copy(
            update={
                "agents": tuple(
                    a.model_copy(update={"comm_radius": 2000}) for a in two_agents.agents
                )
            }
        ),
        scenario_text=two_agents_text,
        port=port,
        clock=VirtualClock(autojump=True),
        decode_message=decode_acl,
        options=RunOptions(speed=0),
    )
    forged = ACLMessage(
        Performative.INFORM,
        sender=AID("commAgent", "demo"),
        receivers=(AID("recAgent", "demo"),),
        content='{"agent": "recAgent"}',
        ontology=PERCEPT_ONTOLOGY,
    )

    async def drive() -> None:
        await _next(port, "commAgent")
        runner.outgoing("commAgent", codec.dumps(forged))
        runner.outgoing("commAgent", _cfp("commAgent", "recAgent", 1))
        await port.arrived.wait()
        runner.stop()

    async with asyncio.TaskGroup() as group:
        group.create_task(runner.run())
        group.create_task(drive())
    assert [codec.loads(p).content for _, p in port.delivered] == ["cfp 1"]
