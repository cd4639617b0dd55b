"""Every QAF and NLE as the scheduler sees them; deadlines, resources, determinism, budgets."""

from __future__ import annotations

import itertools

import pytest

import taems
from scheduler import Criteria, ScheduleStatus, exhaustive_schedule, schedule
from tests.scheduler.structures import group, load, method, nle, task
from tests.scheduler.validator import problems

QUALITY = Criteria(quality=1.0)
THRIFTY = Criteria(quality=0.2, cost=0.8)


def best_methods(text: str, criteria: Criteria = QUALITY) -> tuple[str, ...]:
    result = schedule(load(text), criteria)
    assert result.best is not None
    return result.best.methods


# -- QAFs ------------------------------------------------------------------------------

CHILDREN = method("A1", 2, 1) + method("A2", 5, 1) + method("A3", 3, 1)


@pytest.mark.parametrize("qaf", ["q_min", "q_sum_all", "q_seq_min", "q_seq_max", "q_seq_sum"])
def test_and_like_qafs_need_every_child(qaf: str) -> None:
    chosen = best_methods(group(qaf, "A1", "A2", "A3") + CHILDREN, THRIFTY)
    assert sorted(chosen) == ["A1", "A2", "A3"]


def test_q_seq_last_needs_every_child_and_its_quality_is_the_last_one() -> None:
    structure = load(group("q_seq_last", "A1", "A2", "A3") + CHILDREN)
    best = schedule(structure, QUALITY).best
    assert best is not None
    assert best.methods == ("A1", "A2", "A3")
    assert best.quality == 3.0


@pytest.mark.parametrize("qaf", ["q_max", "q_exactly_one", "q_last"])
def test_or_like_qafs_pick_one_child_by_the_criteria(qaf: str) -> None:
    assert best_methods(group(qaf, "A1", "A2", "A3") + CHILDREN) == ("A2",)


def test_q_exactly_one_never_schedules_two_children() -> None:
    result = schedule(load(group("q_exactly_one", "A1", "A2", "A3") + CHILDREN), QUALITY)
    assert all(len(s.methods) == 1 for s in result.ranked)


def test_q_sum_takes_any_subset_the_criteria_favour() -> None:
    text = group("q_sum", "A1", "A2", "A3") + CHILDREN
    assert sorted(best_methods(text, QUALITY)) == ["A1", "A2", "A3"]
    # When cost matters most, the single best child is the best trade.
    assert best_methods(text, Criteria(quality=0.4, cost=0.6)) == ("A2",)


def test_q_seq_runs_children_in_listed_order_even_against_deadlines() -> None:
    # EDF alone would run Second first (deadline 10); the seq QAF forbids that.
    text = (
        group("q_seq_sum", "First", "Second")
        + method("First", 1, 2)
        + method("Second", 1, 2, extra="(deadline 10)")
    )
    result = schedule(load(text), QUALITY)
    assert result.best is not None
    assert result.best.methods == ("First", "Second")
    assert result.best.quality == 2.0


def test_improving_an_order_never_breaks_a_q_seq_order() -> None:
    # First hinders Second badly, so running Second first would be much shorter; but
    # then Seq earns 0, and the scheduler must not offer that as a schedule.
    text = (
        group("q_sum", "Seq", "Other")
        + task("Seq", "q_seq_sum", "First", "Second")
        + method("First", 1, 1)
        + method("Second", 1, 2)
        + method("Other", 4, 1)
        + nle("hinders", "First", "Second", "(quality_power 0 1) (duration_power 5 1)")
    )
    structure = load(text)
    result = schedule(structure, Criteria(quality=0.3, duration=0.7))
    both = [s.methods for s in result.ranked if {"First", "Second"} <= set(s.methods)]
    assert both and all(m.index("First") < m.index("Second") for m in both)
    assert all(problems(structure, s, agent=None) == [] for s in result.ranked)


def test_weighting_factor_scales_a_child_in_the_choice() -> None:
    text = (
        group("q_max", "Heavy", "Light")
        + method("Heavy", 4, 1)
        + method("Light", 3, 1, extra="(weighting_factor 2)")
    )
    assert best_methods(text) == ("Light",)


# -- NLEs ------------------------------------------------------------------------------


def test_enables_schedules_the_enabler_first_even_outside_the_choice() -> None:
    # Target is the better child of the q_max, but only with Source (another branch) done first.
    text = (
        group("q_max", "Target", "Other")
        + method("Target", 9, 1)
        + method("Other", 2, 1)
        + task("Elsewhere", "q_max", "Source")
        + method("Source", 1, 1)
        + nle("enables", "Source", "Target")
    )
    assert best_methods(text) == ("Source", "Target")


def test_improving_an_order_never_runs_a_method_before_its_enabler() -> None:
    # Source hinders Target badly, so running Target first would be much shorter; but
    # Target would run unenabled and earn 0.
    text = (
        group("q_sum", "Target", "Source")
        + method("Source", 1, 1)
        + method("Target", 3, 2)
        + nle("enables", "Source", "Target")
        + nle("hinders", "Source", "Target", "(quality_power 0 1) (duration_power 5 1)")
    )
    structure = load(text)
    result = schedule(structure, Criteria(quality=0.2, duration=0.8))
    both = [s.methods for s in result.ranked if {"Source", "Target"} <= set(s.methods)]
    assert both and all(m.index("Source") < m.index("Target") for m in both)
    assert all(problems(structure, s, agent=None) == [] for s in result.ranked)


def test_disables_puts_the_target_before_its_source() -> None:
    text = (
        group("q_sum", "Source", "Target")
        + method("Source", 2, 1)
        + method("Target", 5, 1)
        + nle("disables", "Source", "Target")
    )
    assert best_methods(text) == ("Target", "Source")


def test_facilitates_puts_the_source_first_and_shortens_the_target() -> None:
    text = (
        group("q_sum", "Target", "Source")
        + method("Target", 5, 4)
        + method("Source", 1, 1)
        + nle("facilitates", "Source", "Target", "(quality_power 0.5 1) (duration_power 0.5 1)")
    )
    result = schedule(load(text), Criteria(quality=0.5, duration=0.5))
    best = result.best
    assert best is not None
    assert best.methods == ("Source", "Target")
    assert best.elements[1].finish - best.elements[1].start == 2.0
    assert best.quality == 1 + 5 * 1.5


def test_hinders_puts_the_target_before_its_source() -> None:
    text = (
        group("q_sum", "Source", "Target")
        + method("Source", 1, 1)
        + method("Target", 5, 2)
        + nle("hinders", "Source", "Target", "(quality_power 0.5 1) (duration_power 1 1)")
    )
    result = schedule(load(text), QUALITY)
    assert result.best is not None
    assert result.best.methods == ("Target", "Source")
    assert result.best.quality == 6.0


FUEL = "(spec_consumable_resource (label Fuel) (state 1) (depleted_at 1))\n"
DRIVE = method("Drive", 8, 2) + method("Refuel", 1, 1)
CONSUMES = "(spec_consumes (label burn) (from Drive) (to Fuel) (amount 3 1)" + (
    " (model duration_independent))\n"
)
PRODUCES = "(spec_produces (label fill) (from Refuel) (to Fuel) (amount 5 1)" + (
    " (model duration_independent))\n"
)
LIMITS = "(spec_limits (label dry) (from Fuel) (to Drive) (quality_power 1 1))\n"


def test_resource_limits_change_the_order() -> None:
    base = group("q_sum", "Drive", "Refuel") + DRIVE + FUEL + CONSUMES + PRODUCES
    # No limit: the structure's order stands.
    assert best_methods(base) == ("Drive", "Refuel")
    # Fuel below 1 stops Drive earning quality: refuel first.
    result = schedule(load(base + LIMITS), QUALITY)
    assert result.best is not None
    assert result.best.methods == ("Refuel", "Drive")
    assert result.best.quality == 9.0


# -- time ------------------------------------------------------------------------------


def test_a_deadline_forces_the_cheaper_faster_method() -> None:
    methods = method("Thorough", 10, 10, 2) + method("Quick", 4, 3, 1)
    assert best_methods(group("q_max", "Thorough", "Quick") + methods) == ("Thorough",)
    late = group("q_max", "Thorough", "Quick", extra="(deadline 5)") + methods
    assert best_methods(late) == ("Quick",)


def test_a_method_waits_for_its_earliest_start_time() -> None:
    text = group("q_sum", "Later") + method("Later", 1, 2, extra="(earliest_start_time 3)")
    best = schedule(load(text), QUALITY).best
    assert best is not None
    assert best.elements == (("Later", 3.0, 5.0),)


def test_replanning_from_now_keeps_what_was_done() -> None:
    text = group("q_seq_sum", "Move", "Fix") + method("Move", 1, 1) + method("Fix", 6, 10)
    structure = load(text)
    took_longer = {"Move": taems.Observed(start=0.0, quality=1.0, cost=1.0, duration=3.0)}
    result = schedule(structure, QUALITY, now=3.0, executed=took_longer)
    best = result.best
    assert best is not None
    assert best.elements == (("Fix", 3.0, 13.0),)
    assert best.quality == 7.0
    assert best.finish_time == 13.0


# -- determinism and anytime budgets ---------------------------------------------------


def wide_structure() -> taems.Structure:
    branches = []
    text = ""
    for i in range(6):
        text += (
            task(f"T{i}", "q_max", f"M{i}a", f"M{i}b")
            + method(f"M{i}a", 3 + i % 3, 2 + i % 2, 1)
            + method(f"M{i}b", 2 + i % 2, 1, 2)
        )
        branches.append(f"T{i}")
    return load(group("q_sum", *branches) + text)


def test_same_input_same_result() -> None:
    criteria = Criteria(quality=0.5, duration=0.3, cost=0.2)
    first = schedule(wide_structure(), criteria)
    second = schedule(wide_structure(), criteria)
    assert first == second


class TickClock:
    """A fake clock that advances one second each time it is read."""

    def __init__(self) -> None:
        self.ticks = itertools.count()

    def __call__(self) -> float:
        return float(next(self.ticks))


def test_a_spent_budget_returns_the_best_found_so_far() -> None:
    criteria = Criteria(quality=0.5, duration=0.3, cost=0.2)
    full = schedule(wide_structure(), criteria)
    assert full.status is ScheduleStatus.SOLVED
    cut = schedule(wide_structure(), criteria, budget=1.5, clock=TickClock())
    assert cut.status is ScheduleStatus.TIMED_OUT
    assert cut.best is not None
    assert 1 <= len(cut.ranked) < len(full.ranked)
    # Every schedule of the cut run is one the full run also found.
    assert {s.elements for s in cut.ranked} <= {s.elements for s in full.ranked}


def test_a_budget_never_reached_changes_nothing() -> None:
    criteria = Criteria(quality=0.5, duration=0.3, cost=0.2)
    roomy = schedule(wide_structure(), criteria, budget=1e9, clock=TickClock())
    assert roomy == schedule(wide_structure(), criteria)


def test_a_budget_needs_a_clock() -> None:
    with pytest.raises(ValueError, match="clock"):
        schedule(wide_structure(), QUALITY, budget=1.0)


# -- the exhaustive reference ------------------------------------------------------------


@pytest.mark.parametrize(
    "criteria",
    [QUALITY, THRIFTY, Criteria(quality=0.5, duration=0.4, cost=0.1)],
    ids=["quality", "thrifty", "paper"],
)
def test_the_heuristic_matches_the_exhaustive_optimum_on_a_small_structure(
    criteria: Criteria,
) -> None:
    text = (
        group("q_sum", "T", "U")
        + task("T", "q_max", "A", "B")
        + task("U", "q_seq_sum", "C", "D")
        + method("A", 4, 3, 2)
        + method("B", 2, 1, 1)
        + method("C", 1, 1, 1)
        + method("D", 3, 2, 1, extra="(deadline 6)")
        + nle("facilitates", "B", "D", "(quality_power 1 1)")
    )
    structure = load(text)
    exact = exhaustive_schedule(structure, criteria)
    heuristic = schedule(structure, criteria)
    assert exact.best is not None and heuristic.best is not None
    assert (heuristic.best.quality, heuristic.best.cost, heuristic.best.duration) == (
        exact.best.quality,
        exact.best.cost,
        exact.best.duration,
    )
