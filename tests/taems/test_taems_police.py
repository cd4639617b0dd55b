"""The paper's figure 3 example (scenarios/police.ttaems) evaluates to the paper's numbers."""

from pathlib import Path

import taems

POLICE = Path(__file__).parents[2] / "scenarios" / "police.ttaems"

HELP = taems.Commitment(
    label="help",
    type=taems.CommitmentType.DEADLINE,
    from_agent="Police-B",
    to_agent="Police-A",
    task="Help-Remove-Blockage-Team",
    deadline=6.0,
)


def test_schedule_alone_finishes_at_11_with_quality_7_and_cost_11() -> None:
    structure = taems.load(POLICE)
    result = taems.evaluate(structure, structure.schedules[0].pairs(), root="Clear-Blockage")
    assert (result.expected_quality, result.expected_cost, result.expected_finish) == (
        7.0,
        11.0,
        11.0,
    )


def test_schedule_with_committed_help_finishes_at_6_with_quality_11_and_cost_6() -> None:
    structure = taems.load(POLICE)
    result = taems.evaluate(
        structure, structure.schedules[1].pairs(), root="Clear-Blockage", commitments=[HELP]
    )
    assert (result.expected_quality, result.expected_cost, result.expected_finish) == (
        11.0,
        6.0,
        6.0,
    )
    assert result.methods["Remove-Blockage-Team"].active == ("Help-Enables-Team",)


def test_team_method_without_the_commitment_earns_nothing() -> None:
    structure = taems.load(POLICE)
    result = taems.evaluate(structure, structure.schedules[1].pairs(), root="Clear-Blockage")
    assert result.node_quality["Remove-Blockage-Team"] == taems.Distribution.point(0.0)
    assert result.expected_quality == 1.0


def test_commitment_due_before_the_team_method_ends_does_not_cover_it() -> None:
    structure = taems.load(POLICE)
    late = HELP.model_copy(update={"deadline": 5.0})
    result = taems.evaluate(
        structure, structure.schedules[1].pairs(), root="Clear-Blockage", commitments=[late]
    )
    assert result.expected_quality == 1.0


def test_police_b_loses_one_unit_of_weighted_quality_by_helping() -> None:
    structure = taems.load(POLICE)
    free = taems.evaluate(
        structure, [("Patrol-South", 0), ("Patrol-North", 4)], root="Patrol-District"
    )
    helping = taems.evaluate(
        structure, [("Patrol-North", 6), ("Patrol-South", 10)], root="Patrol-District"
    )
    assert 0.5 * (free.expected_quality - helping.expected_quality) == 1.0
