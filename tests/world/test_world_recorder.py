"""Recording and replay: a recorded run replays bit for bit; bad files name the line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from world import Action, MoveTo, Physics, RecordingError, SetVelocity, parse_scenario
from world.radio import MessageRecord, Outcome
from world.recorder import Recorder, load_recording, replay


def _record_run(path: Path, text: str) -> list[np.ndarray]:
    scenario = parse_scenario(text)
    physics = Physics(scenario)
    trajectory = []
    with Recorder(path, scenario_text=text, seed=scenario.world.seed, dt=physics.dt) as rec:
        rec.frame(physics.snapshot())
        plan: dict[int, list[tuple[str, Action]]] = {
            0: [("commAgent", MoveTo((400.0, 200.0)))],
            40: [("recAgent", SetVelocity((-30.0, 5.0))), ("recAgent", MoveTo((410.0, 190.0)))],
        }
        for _ in range(300):
            for agent, action in plan.get(physics.steps, []):
                rec.input(physics.steps, agent, action)
                physics.submit(agent, action)
            physics.step()
            snap = physics.snapshot()
            trajectory.append(snap.positions)
            rec.frame(snap)
        rec.message(MessageRecord(5, "commAgent", "recAgent", "cfp", Outcome.OUT_OF_RANGE, None))
        rec.end({"steps": physics.steps})
    return trajectory


def test_replay_reproduces_the_recorded_frames(tmp_path: Path, two_agents_text: str) -> None:
    path = tmp_path / "run.jsonl"
    trajectory = _record_run(path, two_agents_text)
    recording = load_recording(path)
    assert len(recording.frames) == 301 and len(recording.inputs) == 3
    assert recording.messages[0].outcome is Outcome.OUT_OF_RANGE
    assert recording.summary == {"steps": 300}
    replayed = list(replay(recording))
    assert len(replayed) == 301
    for recorded, again in zip(recording.frames, replayed, strict=True):
        assert recorded.step == again.step
        assert np.array_equal(recorded.positions, again.positions)
        assert np.array_equal(recorded.velocities, again.velocities)
    assert np.array_equal(replayed[-1].positions, trajectory[-1])


def test_bad_recording_names_the_line(tmp_path: Path, two_agents_text: str) -> None:
    path = tmp_path / "run.jsonl"
    _record_run(path, two_agents_text)
    lines = path.read_text().splitlines()
    lines[3] = '{"kind": "input", "step": 1, "agent": "x", "action": {"type": "fly"}}'
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(RecordingError) as info:
        load_recording(path)
    assert info.value.line == 4
    assert "action.type" in info.value.reason


def test_not_a_recording(tmp_path: Path) -> None:
    path = tmp_path / "x.jsonl"
    path.write_text("hello\n")
    with pytest.raises(RecordingError) as info:
        load_recording(path)
    assert info.value.line == 1 and "not JSON" in info.value.reason
