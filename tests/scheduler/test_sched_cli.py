"""``agentrt taems schedule`` prints ranked schedules and draws the best as a Gantt chart."""

from pathlib import Path

import pytest
from PIL import Image

from agentrt.cli import main

POLICE = str(Path(__file__).parents[2] / "scenarios" / "police.ttaems")
PAPER = "quality=0.5,duration=0.4,cost=0.1"


def test_prints_the_ranked_table(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["taems", "schedule", POLICE, "--agent", "Police-A", "--criteria", PAPER])
    out = capsys.readouterr().out
    assert code == 0
    assert "status: solved, 1 schedules" in out
    assert "Move-To-Blockage 0-1, Remove-Blockage-Self 1-11" in out


def test_a_commitment_ranks_the_team_schedule_first(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["taems", "schedule", POLICE, "--agent", "Police-A", "--criteria", PAPER]
    code = main([*argv, "--commit", "Help-Remove-Blockage-Team@6"])
    rows = capsys.readouterr().out.splitlines()
    assert code == 0
    first = rows[2].split()
    assert first[:6] == ["1", "1.000", "11.000", "6.000", "6.000", "6.000"]


def test_draws_the_best_schedule_as_a_png(tmp_path: Path) -> None:
    chart = tmp_path / "best.png"
    code = main(["taems", "schedule", POLICE, "--agent", "Police-A", "--gantt", str(chart)])
    assert code == 0
    with Image.open(chart) as image:
        assert image.format == "PNG"
        width, height = image.size
        # One row per scheduled method (two) plus the title and the time axis.
        assert (width, height) == (900, 28 * 5)
        # The bar of Remove-Blockage-Self (t = 1..11) is drawn in colour on its row.
        assert image.getpixel((600, 2 * 28 + 14)) != (255, 255, 255)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--criteria", "speed=1"], "unknown field 'speed'"),
        (["--commit", "Help"], "expected TASK@DEADLINE"),
        (["--agent", "Nobody"], "agent 'Nobody' has no task group"),
    ],
)
def test_bad_input_is_named_and_exits_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["taems", "schedule", POLICE, *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["taems", "schedule", str(tmp_path / "none.ttaems")]) == 2
    assert "none.ttaems" in capsys.readouterr().err


def test_a_zero_budget_returns_the_first_schedule_as_timed_out(
    capsys: pytest.CaptureFixture[str],
) -> None:
    # A spent budget is noticed at the first check, after the first schedule is built.
    code = main(["taems", "schedule", POLICE, "--agent", "Police-A", "--budget", "0"])
    out = capsys.readouterr().out
    assert code == 0
    assert out.startswith("status: timed_out, 1 schedules")
