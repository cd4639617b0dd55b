"""The paper's figures 3 and 4 from the shipped scenarios/police.ttaems (TAEMS.md section 8)."""

import dataclasses
from pathlib import Path

import pytest

import taems
from scheduler import (
    CoordinationRequest,
    Criteria,
    Schedule,
    ScheduleStatus,
    Verdict,
    coordination_requests,
    evaluate_request,
    reconsider,
    schedule,
)

POLICE = Path(__file__).parents[2] / "scenarios" / "police.ttaems"
PAPER = Criteria(quality=0.5, duration=0.4, cost=0.1)
HELP = "Help-Remove-Blockage-Team"


@pytest.fixture(scope="module")
def police() -> taems.Structure:
    return taems.load(POLICE)


def request(police: taems.Structure) -> CoordinationRequest:
    (only,) = coordination_requests(police, PAPER, agent="Police-A")
    return only


def test_alone_the_best_schedule_finishes_at_11_with_quality_7_and_cost_11(
    police: taems.Structure,
) -> None:
    result = schedule(police, PAPER, agent="Police-A")
    assert result.status is ScheduleStatus.SOLVED
    best = result.best
    assert best is not None
    assert best.methods == ("Move-To-Blockage", "Remove-Blockage-Self")
    assert (best.finish_time, best.quality, best.cost) == (11.0, 7.0, 11.0)


def test_with_police_b_s_help_it_finishes_at_6_with_quality_11_and_cost_6(
    police: taems.Structure,
) -> None:
    granted = request(police).commitment()
    result = schedule(police, PAPER, agent="Police-A", commitments=[granted])
    best = result.best
    assert best is not None
    assert best.methods == ("Move-To-Blockage", "Remove-Blockage-Team")
    assert (best.finish_time, best.quality, best.cost) == (6.0, 11.0, 6.0)
    # Both schedules of figure 3 are ranked; the one with help wins on every criterion.
    assert [s.quality for s in result.ranked[:2]] == [11.0, 7.0]
    assert [s.rating for s in result.ranked[:2]] == pytest.approx([1.0, 0.0])


def test_the_toolkit_emits_the_request_of_figure_4(police: taems.Structure) -> None:
    got = request(police)
    assert (got.from_agent, got.to_agent, got.task) == ("Police-A", "Police-B", HELP)
    assert got.deadline == 6.0
    assert got.gain == pytest.approx(2.0)
    assert got.earliest_start_time == 1.0  # the joint action's start: the team method's


def test_police_b_grants_when_its_loss_is_below_the_gain(police: taems.Structure) -> None:
    # Police-B valuing quality only at 0.5: its patrols drop from 5 to 3, loss 1.0 < 2.0.
    decision = evaluate_request(police, Criteria(quality=0.5), request(police))
    assert decision.verdict is Verdict.ACCEPT
    assert decision.loss == pytest.approx(1.0)
    assert decision.schedule is not None
    help_element = decision.schedule.elements[0]
    assert (help_element.method, help_element.start, help_element.finish) == (HELP, 1.0, 6.0)


def test_police_b_counter_proposes_when_its_loss_reaches_the_gain(
    police: taems.Structure,
) -> None:
    # Valuing quality at 1.0 the loss is 2.0: a tie rejects the requested window...
    decision = evaluate_request(police, Criteria(quality=1.0), request(police))
    assert decision.verdict is Verdict.COUNTER
    assert decision.loss == pytest.approx(2.0)
    # ...but after Patrol-South (0-4) it can help at no loss at all.
    proposal = decision.proposal
    assert proposal is not None
    assert (proposal.earliest_start_time, proposal.deadline) == (4.0, 9.0)
    assert decision.schedule is not None
    assert decision.schedule.methods == ("Patrol-South", HELP, "Patrol-North")
    # Police-A re-evaluates: the later help still gains it 2.0, so it takes it.
    taken = reconsider(police, PAPER, proposal)
    assert taken is not None
    assert taken.gain == pytest.approx(2.0)
    with_later_help = schedule(police, PAPER, agent="Police-A", commitments=[taken.commitment()])
    assert with_later_help.best is not None
    assert with_later_help.best.elements[-1] == ("Remove-Blockage-Team", 4.0, 9.0)


def test_police_b_rejects_when_it_may_not_counter_propose(police: taems.Structure) -> None:
    decision = evaluate_request(police, Criteria(quality=1.0), request(police), counter=False)
    assert decision.verdict is Verdict.REJECT
    assert decision.proposal is None and decision.schedule is None


def test_a_request_without_gain_is_rejected_even_at_no_loss(police: taems.Structure) -> None:
    nothing = dataclasses.replace(request(police), gain=0.0)
    decision = evaluate_request(police, PAPER, nothing)
    assert decision.loss == 0.0
    assert decision.verdict is Verdict.REJECT


def test_the_gain_function_is_pluggable(police: taems.Structure) -> None:
    def time_saved(with_: Schedule | None, without: Schedule | None, criteria: Criteria) -> float:
        assert with_ is not None and without is not None
        return criteria.duration * (without.finish_time - with_.finish_time)

    (by_time,) = coordination_requests(police, PAPER, agent="Police-A", gain=time_saved)
    assert by_time.gain == pytest.approx(0.4 * (11 - 6))

    def nothing(with_: Schedule | None, without: Schedule | None, criteria: Criteria) -> float:
        return 0.0

    assert coordination_requests(police, PAPER, agent="Police-A", gain=nothing) == []
