"""The radio model: in range arrives, out of range never does, loss is seeded."""

from __future__ import annotations

import numpy as np

from world import MoveTo, Physics, Scenario, parse_scenario
from world.radio import Outcome, Radio
from world.scenario import CommsSpec


def test_out_of_range_is_dropped_in_range_is_delivered(two_agents: Scenario) -> None:
    physics = Physics(two_agents)
    radio = Radio(two_agents.comms, two_agents.world.dt, np.random.default_rng(0))
    far = physics.snapshot()  # 680 m apart, 300 m radios
    [record] = radio.send(far, "commAgent", ("recAgent",), "cfp", b"hello")
    assert record.outcome is Outcome.OUT_OF_RANGE and record.deliver_step is None
    assert radio.due(far.step) == [] and radio.in_flight == 0
    physics.submit("commAgent", MoveTo((500.0, 200.0)))
    for _ in range(600):
        physics.step()
    near = physics.snapshot()
    [record] = radio.send(near, "commAgent", ("recAgent",), "cfp", b"hello")
    assert record.outcome is Outcome.DELIVERED
    assert radio.due(near.step) == [("recAgent", b"hello")]


def test_loss_is_reproducible_from_the_seed(two_agents_text: str) -> None:
    scenario = parse_scenario(two_agents_text.replace("comm_radius = 300", "comm_radius = 2000"))
    snap = Physics(scenario).snapshot()
    comms = CommsSpec(loss=0.3)

    def outcomes(seed: int) -> list[Outcome]:
        radio = Radio(comms, scenario.world.dt, np.random.default_rng(seed))
        return [radio.send(snap, "commAgent", ("recAgent",), "inform", b"x")[0].outcome
                for _ in range(200)]  # fmt: skip

    first = outcomes(11)
    assert first == outcomes(11)
    assert first != outcomes(12)
    assert set(first) == {Outcome.LOST, Outcome.DELIVERED}
    assert 30 < first.count(Outcome.LOST) < 90


def test_latency_delays_delivery_by_whole_steps(two_agents_text: str) -> None:
    scenario = parse_scenario(two_agents_text.replace("comm_radius = 300", "comm_radius = 2000"))
    snap = Physics(scenario).snapshot()
    radio = Radio(CommsSpec(latency=0.05), scenario.world.dt, np.random.default_rng(0))
    [record] = radio.send(snap, "recAgent", ("commAgent",), "inform", b"y")
    assert record.deliver_step == snap.step + 3  # 0.05 s at dt 0.02, rounded up
    assert radio.due(snap.step + 2) == []
    assert radio.due(snap.step + 3) == [("commAgent", b"y")]


def test_unembodied_receivers_are_wired(two_agents: Scenario) -> None:
    radio = Radio(two_agents.comms, two_agents.world.dt, np.random.default_rng(0))
    snap = Physics(two_agents).snapshot()
    records = radio.send(snap, "commAgent", ("df", "recAgent"), "request", b"p")
    assert [r.outcome for r in records] == [Outcome.WIRED, Outcome.OUT_OF_RANGE]
    assert radio.due(snap.step) == [("df", b"p")]
