"""The DOT visualiser, the Graphviz adapter and ``agentrt taems check|show|dot``."""

import shutil
from pathlib import Path

import pytest

import taems
from agentrt.cli import main
from taems.dot import to_dot
from taems.io.graphviz import render
from tests.taems.corpus import SCENARIOS

POLICE = SCENARIOS / "police.ttaems"
HELP = ["--commit", "Help-Remove-Blockage-Team=6"]


def test_dot_shows_distributions_qafs_and_labelled_nles() -> None:
    structure = taems.load(POLICE)
    text = to_dot(structure)
    assert text.startswith("digraph taems {")
    assert "Remove-Blockage-Team\\nQ:[10.0, 1.0]\\nC:[5.0, 1.0]\\nD:[5.0, 1.0]" in text
    assert "Remove-Blockage\\nq_max" in text
    assert '"Clear-Blockage" -> "Move-To-Blockage";' in text
    assert '"Help-Remove-Blockage-Team" -> "Remove-Blockage-Team" [style=dashed' in text
    assert 'label="enables"' in text
    assert 'label="Police-B"' in text  # one cluster per agent


def test_dot_with_an_evaluation_shows_what_ran_when() -> None:
    structure = taems.load(POLICE)
    promise = taems.Commitment(label="c", task="Help-Remove-Blockage-Team", deadline=6.0)
    evaluation = taems.evaluate(
        structure, structure.schedules[1].pairs(), commitments=[promise], root="Clear-Blockage"
    )
    text = to_dot(structure, evaluation)
    assert "ran 1-6\\nQ=10 C=5 D=5" in text
    assert 'label="enables (active)"' in text
    assert "Quality 11  Cost 6  Duration 6  Finish 6" in text


def test_render_without_graphviz_writes_dot_text_and_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    result = render("digraph g {}\n", tmp_path / "out.svg")
    assert not result.rendered
    assert result.path == tmp_path / "out.dot"
    assert result.path.read_text() == "digraph g {}\n"
    assert "Graphviz 'dot' is not installed" in result.message
    assert not (tmp_path / "out.svg").exists()


def test_render_to_a_dot_file_writes_text(tmp_path: Path) -> None:
    result = render("digraph g {}\n", tmp_path / "out.dot")
    assert (result.rendered, result.path.read_text()) == (False, "digraph g {}\n")


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
def test_render_with_graphviz_draws_svg(tmp_path: Path) -> None:
    text = to_dot(taems.load(POLICE))
    result = render(text, tmp_path / "police.svg")
    assert result.rendered
    svg = result.path.read_text()
    assert "<svg" in svg and "q_max" in svg  # Graphviz escapes hyphens in labels


def test_cli_check_accepts_the_shipped_files(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["taems", "check", str(POLICE), str(SCENARIOS / "rescue.ttaems")]) == 0
    out = capsys.readouterr().out
    assert "police.ttaems: ok (9 nodes, 6 methods, 1 interrelationships, 2 agents)" in out


def test_cli_check_prints_every_error_with_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.ttaems"
    bad.write_text("(spec_task_group (label T) (subtasks A B))\n(spec_method (label A))\n")
    assert main(["taems", "check", str(bad)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{bad}:1:28: T: unknown subtask 'B'",
        f"{bad}:2:1: A: a method needs at least one outcome",
    ]


def test_cli_check_reports_a_parse_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.ttaems"
    bad.write_text("(spec_task (label T) (qaf sometimes))\n")
    assert main(["taems", "check", str(bad)]) == 1
    assert capsys.readouterr().err.startswith(f"{bad}:1:22: in spec_task expected a QAF")


def test_cli_show_prints_the_tree_and_the_schedule(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["taems", "show", str(POLICE), "--schedule", "Schedule-Team", "--root", "Clear-Blockage"]
    assert main([*args, *HELP]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "Clear-Blockage [task group q_seq_sum @Police-A]  E[Q]=11"
    assert out[1].startswith("├── Move-To-Blockage [method @Police-A] Q [1:1] C [1:1] D [1:1]")
    assert out[-1] == "schedule: E[Q]=11 E[C]=6 E[D]=6 finish 6"


def test_cli_show_takes_an_inline_schedule_and_rejects_a_malformed_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    inline = "Move-To-Blockage=0,Remove-Blockage-Self=1"
    assert (
        main(["taems", "show", str(POLICE), "--schedule", inline, "--root", "Clear-Blockage"]) == 0
    )
    assert capsys.readouterr().out.splitlines()[-1] == "schedule: E[Q]=7 E[C]=11 E[D]=11 finish 11"
    assert main(["taems", "show", str(POLICE), "--schedule", "Move-To-Blockage@0"]) == 2
    assert "expected --schedule METHOD=START" in capsys.readouterr().err


def test_cli_dot_writes_a_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "police.dot"
    assert (
        main(["taems", "dot", str(POLICE), "--schedule", "Schedule-Team", *HELP, "-o", str(out)])
        == 0
    )
    assert "ran 1-6" in out.read_text()
    assert capsys.readouterr().out.strip() == f"wrote DOT text to {out}"


def test_the_benchmark_runs_on_a_small_structure(capsys: pytest.CaptureFixture[str]) -> None:
    from benchmarks.taems import main as benchmark

    benchmark(200, 1, 1)
    out = capsys.readouterr().out
    assert "methods: 200" in out and "evaluate, structure reused" in out
