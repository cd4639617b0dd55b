"""``agentrt world`` and ``agentrt render`` from the command line; pinned exports."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

import world
from agentrt.cli import main
from world import MoveTo, Physics, parse_scenario
from world.recorder import Recorder


def test_world_rejects_a_bad_scenario_naming_file_and_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[[agents]]\nname = "a"\nposition = [1, 2]\nradius = "big"\n')
    assert main(["world", "--scenario", str(bad), "--platform", "p"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: agents[0].radius:" in err and "number" in err


def test_render_writes_a_gif_and_pngs(
    tmp_path: Path, two_agents_text: str, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = parse_scenario(two_agents_text)
    physics = Physics(scenario)
    run = tmp_path / "run.jsonl"
    with Recorder(run, scenario_text=two_agents_text, seed=0, dt=physics.dt) as rec:
        rec.input(0, "commAgent", MoveTo((400.0, 200.0)))
        physics.submit("commAgent", MoveTo((400.0, 200.0)))
        for _ in range(30):
            physics.step()
            rec.frame(physics.snapshot())
    out = tmp_path / "run.gif"
    assert main(["render", str(run), "--out", str(out), "--every", "3", "--png-dir",
                 str(tmp_path / "png")]) == 0  # fmt: skip
    assert "wrote 11 frames" in capsys.readouterr().out
    with Image.open(out) as gif:
        assert getattr(gif, "n_frames", 1) == 11  # every third, plus the last
    assert len(list((tmp_path / "png").glob("frame_*.png"))) == 11


def test_render_reports_a_bad_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = tmp_path / "run.jsonl"
    run.write_text('{"kind": "header", "version": 99}\n')
    assert main(["render", str(run)]) == 2
    assert f"{run}:1:" in capsys.readouterr().err


def test_world_exports_are_pinned() -> None:
    assert sorted(world.__all__) == sorted(
        [
            "Act", "Action", "ActionError", "CommGraph", "MessageRecord", "MoveTo", "Outcome",
            "Pairs", "Percept", "Perception", "Physics", "Radio", "Recorder", "Recording",
            "RecordingError", "Scenario", "ScenarioError", "SeenAgent", "SeenObject",
            "SetVelocity", "Snapshot", "Stop", "WorldError", "comm_graph", "decode_action",
            "decode_percept", "encode_action", "encode_percept", "goal_reached",
            "in_comm_range", "load_recording", "load_scenario", "pairs_within",
            "pairs_within_naive", "parse_scenario", "perceive_all", "replay",
        ]
    )  # fmt: skip
    for name in world.__all__:
        assert getattr(world, name) is not None
