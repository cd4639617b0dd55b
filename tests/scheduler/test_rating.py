"""The DTC relative rating on tables of expected values (TAEMS.md section 6)."""

import doctest

import pytest
from hypothesis import given
from hypothesis import strategies as st

import scheduler.criteria
import scheduler.rating
from scheduler import Criteria, CriteriaError, Metrics, rate

PAPER = Criteria(quality=0.5, duration=0.4, cost=0.1)


def test_paper_schedules_rate_zero_and_the_sum_of_weights() -> None:
    alone = Metrics(quality=7.0, cost=11.0, duration=11.0)
    helped = Metrics(quality=11.0, cost=6.0, duration=6.0)
    assert rate([alone, helped], PAPER) == pytest.approx([0.0, 1.0])


def test_each_criterion_is_normalised_over_the_set() -> None:
    table = [
        Metrics(quality=10.0, cost=4.0, duration=8.0),
        Metrics(quality=5.0, cost=2.0, duration=4.0),
        Metrics(quality=0.0 + 7.5, cost=3.0, duration=6.0),
    ]
    # quality: 1, 0, 0.5; cost (less is better): 0, 1, 0.5; duration: 0, 1, 0.5
    expected = [0.5 * 1, 0.1 * 1 + 0.4 * 1, 0.5 * 0.5 + 0.1 * 0.5 + 0.4 * 0.5]
    assert rate(table, PAPER) == pytest.approx(expected)


def test_rating_is_relative_to_the_set_compared() -> None:
    a = Metrics(quality=6.0, cost=5.0, duration=5.0)
    b = Metrics(quality=8.0, cost=5.0, duration=5.0)
    c = Metrics(quality=10.0, cost=5.0, duration=5.0)
    assert rate([a, b], PAPER)[1] == pytest.approx(0.5)
    assert rate([a, b, c], PAPER)[1] == pytest.approx(0.25)


def test_a_criterion_on_which_all_tie_contributes_nothing() -> None:
    table = [Metrics(5.0, 3.0, 2.0), Metrics(5.0, 3.0, 2.0)]
    assert rate(table, PAPER) == [0.0, 0.0]


def test_zero_quality_is_rated_minus_one_and_does_not_stretch_the_scale() -> None:
    table = [
        Metrics(quality=0.0, cost=0.0, duration=0.0),
        Metrics(quality=4.0, cost=2.0, duration=2.0),
        Metrics(quality=8.0, cost=4.0, duration=4.0),
    ]
    ratings = rate(table, PAPER)
    assert ratings[0] == -1.0
    # Without the zero-quality candidate, the cheap one wins cost and duration fully.
    assert ratings[1:] == pytest.approx([0.5, 0.5])


def test_bounds_make_a_schedule_unacceptable() -> None:
    table = [Metrics(10.0, 9.0, 9.0), Metrics(6.0, 2.0, 2.0)]
    assert rate(table, Criteria(quality=1.0, cost_limit=5.0))[0] == -1.0
    assert rate(table, Criteria(quality=1.0, duration_limit=5.0))[0] == -1.0
    assert rate(table, Criteria(quality=1.0, quality_threshold=7.0))[1] == -1.0


def test_certainty_prefers_the_smaller_spread() -> None:
    steady = Metrics(quality=5.0, cost=1.0, duration=1.0, quality_sd=0.0)
    risky = Metrics(quality=5.0, cost=1.0, duration=1.0, quality_sd=3.0)
    assert rate([steady, risky], Criteria(quality=1.0, quality_certainty=1.0)) == [1.0, 0.0]


def test_no_candidates_no_ratings() -> None:
    assert rate([], PAPER) == []


metric = st.floats(min_value=0.0, max_value=1e6, allow_nan=False)


Row = tuple[float, float, float]


@given(st.lists(st.tuples(metric, metric, metric), min_size=1, max_size=8))
def test_ratings_lie_between_zero_and_the_sum_of_weights(rows: list[Row]) -> None:
    ratings = rate([Metrics(*row) for row in rows], PAPER)
    for (quality, _, _), rating in zip(rows, ratings, strict=True):
        if quality <= 0:
            assert rating == -1.0
        else:
            assert -1e-9 <= rating <= 1.0 + 1e-9


@given(st.lists(st.tuples(metric, metric, metric), min_size=2, max_size=8))
def test_a_dominating_candidate_rates_at_least_as_high(rows: list[Row]) -> None:
    best = Metrics(max(r[0] for r in rows) + 1.0, min(r[1] for r in rows), min(r[2] for r in rows))
    ratings = rate([best, *(Metrics(*row) for row in rows)], PAPER)
    assert ratings[0] == max(ratings)


def test_criteria_reject_negative_missing_and_non_finite_weights() -> None:
    with pytest.raises(CriteriaError, match="'cost'"):
        Criteria(cost=-1.0)
    with pytest.raises(CriteriaError, match="at least one weight"):
        Criteria(quality=0.0)
    with pytest.raises(CriteriaError, match="'duration'"):
        Criteria(duration=float("nan"))
    with pytest.raises(CriteriaError, match="'cost_limit'"):
        Criteria(cost_limit=float("inf"))


def test_criteria_parse_reads_the_cli_text() -> None:
    assert Criteria.parse("quality=0.5,duration=0.4,cost=0.1") == PAPER
    assert Criteria.parse("quality=1, cost_limit=3").cost_limit == 3.0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("quality", "expected field=number"),
        ("speed=1", "unknown field 'speed'"),
        ("quality=high", "expected a number after '=', got 'high'"),
    ],
)
def test_criteria_parse_names_the_bad_item(text: str, message: str) -> None:
    with pytest.raises(CriteriaError, match=message):
        Criteria.parse(text)


@pytest.mark.parametrize("module", [scheduler.criteria, scheduler.rating])
def test_doctests(module: object) -> None:
    failures, _ = doctest.testmod(module)  # type: ignore[arg-type]
    assert failures == 0
