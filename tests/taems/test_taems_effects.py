"""Every NLE kind and its timing, deadlines and earliest starts, and resources."""

import pytest

import taems
from tests.taems.corpus import method, task

D = taems.Distribution


def pair(kind: str, powers: str = "", delay: str = "") -> taems.Structure:
    """Source (agent A, q 10, d 2) -> Target (agent B, q 4, d 2, c 2) under one NLE."""
    return taems.loads(
        task("Root", "q_sum", "Source", "Target")
        + method("Source", 10, 2, agent="A")
        + method("Target", 4, 2, 2, agent="B")
        + f"(spec_{kind} (label nle) (from Source) (to Target) {powers} {delay})\n"
    )


POWERS = "(quality_power 0.5 1) (duration_power 0.5 1) (cost_power 0.5 1)"


def target(structure: taems.Structure, target_start: float) -> taems.MethodResult:
    return taems.evaluate(structure, [("Source", 0), ("Target", target_start)]).methods["Target"]


@pytest.mark.parametrize(("start", "quality"), [(1.0, 0.0), (2.0, 4.0), (5.0, 4.0)])
def test_enables_gives_quality_only_once_the_source_has_finished(
    start: float, quality: float
) -> None:
    result = target(pair("enables"), start)
    assert result.quality == D.point(quality)
    assert result.cost == D.point(2.0)
    assert result.duration == D.point(2.0)


@pytest.mark.parametrize(("start", "quality"), [(3.0, 0.0), (4.0, 4.0)])
def test_enables_waits_for_its_delay(start: float, quality: float) -> None:
    result = target(pair("enables", delay="(delay 2 1)"), start)
    assert result.quality == D.point(quality)


def test_enables_from_a_source_with_uncertain_duration_mixes_with_zero() -> None:
    text = (
        task("Root", "q_sum", "Source", "Target")
        + "(spec_method (label Source) (agent A) (outcomes (o (density 1)"
        " (quality_distribution 10 1) (duration_distribution 1 0.5 3 0.5))))\n"
        + method("Target", 4, 2, agent="B")
        + "(spec_enables (label nle) (from Source) (to Target))\n"
    )
    result = target(taems.loads(text), 2.0)
    assert result.enabled == 0.5
    assert result.quality == D([(0.0, 0.5), (4.0, 0.5)])


def test_enables_within_one_agent_holds_whatever_the_source_took() -> None:
    text = (
        task("Root", "q_sum", "Source", "Target")
        + "(spec_method (label Source) (agent A) (outcomes (o (density 1)"
        " (quality_distribution 10 1) (duration_distribution 1 0.5 3 0.5))))\n"
        + method("Target", 4, 2, agent="A")
        + "(spec_enables (label nle) (from Source) (to Target))\n"
    )
    result = target(taems.loads(text), 1.0)
    assert result.quality == D.point(4.0)
    assert result.start == D([(1.0, 0.5), (3.0, 0.5)])


def test_enables_from_a_task_needs_the_task_to_have_quality() -> None:
    text = (
        task("Root", "q_sum", "Both", "Target")
        + task("Both", "q_min", "S1", "S2", group=False)
        + method("S1", 1, 1, agent="A")
        + method("S2", 1, 1, agent="A")
        + method("Target", 4, 1, agent="B")
        + "(spec_enables (label nle) (from Both) (to Target))\n"
    )
    structure = taems.loads(text)
    half = taems.evaluate(structure, [("S1", 0), ("Target", 2)])
    assert half.methods["Target"].quality == D.point(0.0)
    full = taems.evaluate(structure, [("S1", 0), ("S2", 1), ("Target", 2)])
    assert full.methods["Target"].quality == D.point(4.0)


@pytest.mark.parametrize(("start", "quality"), [(1.0, 4.0), (2.0, 0.0)])
def test_disables_zeroes_quality_once_the_source_has_finished(start: float, quality: float) -> None:
    assert target(pair("disables"), start).quality == D.point(quality)


def test_facilitates_at_full_source_quality() -> None:
    result = target(pair("facilitates", POWERS), 2.0)
    assert (result.quality, result.duration, result.cost) == (
        D.point(6.0),
        D.point(1.0),
        D.point(1.0),
    )
    assert result.finish == D.point(3.0)


def test_facilitates_has_no_effect_before_the_source_finishes() -> None:
    result = target(pair("facilitates", POWERS), 1.0)
    assert (result.quality, result.duration, result.active) == (D.point(4.0), D.point(2.0), ())


def test_facilitates_scales_with_the_fraction_of_the_source_maximum() -> None:
    text = (
        task("Root", "q_sum", "Source", "Target")
        + "(spec_method (label Source) (agent A) (outcomes (o (density 1)"
        " (quality_distribution 0 0.5 10 0.5) (duration_distribution 2 1))))\n"
        + method("Target", 4, 2, 2, agent="B")
        + f"(spec_facilitates (label nle) (from Source) (to Target) {POWERS})\n"
    )
    result = target(taems.loads(text), 2.0)  # r = E[Q] / Qmax = 5 / 10
    assert result.quality == D.point(4.0 * 1.25)
    assert result.duration == D.point(2.0 * 0.75)


def test_hinders() -> None:
    result = target(pair("hinders", POWERS), 2.0)
    assert (result.quality, result.duration, result.cost) == (
        D.point(2.0),
        D.point(3.0),
        D.point(3.0),
    )


def test_hinders_with_an_uncertain_power_uses_its_expected_value() -> None:
    powers = "(quality_power 0.0 0.5 1.0 0.5)"
    assert target(pair("hinders", powers), 2.0).quality == D.point(2.0)


def test_a_method_starts_no_earlier_than_its_est() -> None:
    structure = taems.loads(
        task("Root", "q_sum", "M") + method("M", 3, 2, extra="(earliest_start_time 5)")
    )
    result = taems.evaluate(structure, [("M", 1)])
    assert result.methods["M"].start == D.point(5.0)
    assert result.expected_finish == 7.0


def test_a_task_est_and_arrival_time_apply_to_its_methods() -> None:
    est = taems.loads(
        task("Root", "q_sum", "M", extra="(earliest_start_time 4)") + method("M", 3, 2)
    )
    assert taems.evaluate(est, [("M", 0)]).methods["M"].start == D.point(4.0)
    arrival = taems.loads(task("Root", "q_sum", "M", extra="(arrival_time 6)") + method("M", 3, 2))
    assert taems.evaluate(arrival, [("M", 0)]).methods["M"].start == D.point(6.0)


@pytest.mark.parametrize(("deadline", "quality"), [(4.0, 3.0), (3.0, 0.0)])
def test_a_method_finishing_after_its_deadline_earns_nothing(
    deadline: float, quality: float
) -> None:
    structure = taems.loads(
        task("Root", "q_sum", "M") + method("M", 3, 2, extra=f"(deadline {deadline})")
    )
    result = taems.evaluate(structure, [("M", 2)])
    assert result.expected_quality == quality
    assert result.expected_cost == 1.0


def test_a_deadline_on_an_uncertain_duration_keeps_the_on_time_share() -> None:
    structure = taems.loads(
        task("Root", "q_sum", "M")
        + "(spec_method (label M) (agent A) (deadline 3) (outcomes (o (density 1)"
        " (quality_distribution 8 1) (duration_distribution 2 0.25 4 0.75))))\n"
    )
    result = taems.evaluate(structure, [("M", 0)]).methods["M"]
    assert result.on_time == 0.25
    assert result.quality == D([(0.0, 0.75), (8.0, 0.25)])


def test_a_late_start_of_the_previous_method_pushes_the_next() -> None:
    structure = taems.loads(
        task("Root", "q_sum", "M1", "M2") + method("M1", 1, 5) + method("M2", 1, 1)
    )
    result = taems.evaluate(structure, [("M1", 0), ("M2", 2)])
    assert result.methods["M2"].start == D.point(5.0)
    assert result.methods["M2"].scheduled_start == 2.0


# -- resources --------------------------------------------------------------------------


def resource_case(resource: str, consumer: str, victim_start: float) -> taems.Structure:
    del victim_start
    return taems.loads(
        task("Root", "q_sum", "Consumer", "Victim")
        + method("Consumer", 1, 4, agent="A")
        + method("Victim", 6, 2, 2, agent="B")
        + resource
        + consumer
        + "(spec_limits (label lim) (from R) (to Victim) (quality_power 0.5 1)"
        " (duration_power 1 1))\n"
    )


FUEL = "(spec_consumable_resource (label R) (state 10) (depleted_at 0))\n"
BANDWIDTH = "(spec_non_consumable_resource (label R) (state 10) (depleted_at 0))\n"


def consumes(amount: float, model: str = "per_time_unit", source: str = "Consumer") -> str:
    return (
        f"(spec_consumes (label use) (from {source}) (to R) (amount {amount} 1) (model {model}))\n"
    )


def test_a_consumable_resource_depleted_during_the_run_limits_the_method() -> None:
    structure = resource_case(FUEL, consumes(3.0), 0)  # 3 per unit over 4 units: 12 > 10
    result = taems.evaluate(structure, [("Consumer", 0), ("Victim", 5)]).methods["Victim"]
    assert result.quality == D.point(3.0)
    assert result.duration == D.point(4.0)
    assert result.active == ("lim",)


def test_a_consumable_resource_within_bounds_does_not_limit() -> None:
    structure = resource_case(FUEL, consumes(2.0), 0)  # 8 of 10
    result = taems.evaluate(structure, [("Consumer", 0), ("Victim", 5)]).methods["Victim"]
    assert (result.quality, result.active) == (D.point(6.0), ())


def test_a_duration_independent_amount_is_a_lump_sum() -> None:
    structure = resource_case(FUEL, consumes(11.0, "duration_independent"), 0)
    result = taems.evaluate(structure, [("Consumer", 0), ("Victim", 1)]).methods["Victim"]
    assert result.active == ("lim",)


def test_produces_replenishes_a_consumable_resource() -> None:
    producer = (
        method("Refuel", 0, 1, agent="C")
        + "(spec_produces (label refill) (from Refuel) (to R) (amount 5 1)"
        " (model duration_independent))\n"
    )
    text = (
        task("Root", "q_sum", "Consumer", "Victim", "Refuel")
        + method("Consumer", 1, 4, agent="A")
        + method("Victim", 6, 2, 2, agent="B")
        + FUEL
        + consumes(3.0)
        + producer
        + "(spec_limits (label lim) (from R) (to Victim) (quality_power 0.5 1))\n"
    )
    structure = taems.loads(text)
    result = taems.evaluate(structure, [("Refuel", 0), ("Consumer", 0), ("Victim", 5)])
    assert result.methods["Victim"].quality == D.point(6.0)


def test_a_non_consumable_resource_is_limited_only_while_the_consumer_runs() -> None:
    structure = resource_case(BANDWIDTH, consumes(11.0), 0)
    during = taems.evaluate(structure, [("Consumer", 0), ("Victim", 1)]).methods["Victim"]
    after = taems.evaluate(structure, [("Consumer", 0), ("Victim", 4)]).methods["Victim"]
    assert during.active == ("lim",)
    assert after.active == ()


def test_a_resource_overloaded_above_its_bound_limits() -> None:
    overload = "(spec_non_consumable_resource (label R) (state 5) (overloaded_at 8))\n"
    producer = "(spec_produces (label use) (from Consumer) (to R) (amount 4 1))\n"
    structure = resource_case(overload, producer, 0)
    result = taems.evaluate(structure, [("Consumer", 0), ("Victim", 1)]).methods["Victim"]
    assert result.active == ("lim",)


# -- runtime state ---------------------------------------------------------------------


def test_executed_methods_count_with_their_observed_outcome() -> None:
    structure = taems.loads(
        task("Root", "q_sum", "M1", "M2") + method("M1", 5, 2) + method("M2", 1, 1)
    )
    observed = {"M1": taems.Observed(start=0.0, quality=3.5, cost=2.0, duration=3.0)}
    result = taems.evaluate(structure, [("M2", 2)], executed=observed)
    assert result.methods["M1"].observed
    assert result.methods["M2"].start == D.point(3.0)
    assert (result.expected_quality, result.expected_cost, result.expected_finish) == (
        4.5,
        3.0,
        4.0,
    )


def test_unknown_or_repeated_methods_are_rejected() -> None:
    structure = taems.loads(task("Root", "q_sum", "M") + method("M", 1, 1))
    with pytest.raises(taems.EvaluationError, match="'X' is not a method"):
        taems.evaluate(structure, [("X", 0)])
    with pytest.raises(taems.EvaluationError, match="scheduled twice"):
        taems.evaluate(structure, [("M", 0), ("M", 2)])
    with pytest.raises(taems.EvaluationError, match="'Root' is not a method"):
        taems.evaluate(structure, [("Root", 0)])


def test_a_nonlocal_task_in_a_tree_earns_the_committed_quality() -> None:
    text = (
        task("Root", "q_sum", "Mine", "Theirs")
        + method("Mine", 2, 1)
        + "(spec_task (label Theirs) (agent B) (nonlocal) (deadline 10))\n"
    )
    structure = taems.loads(text)
    assert taems.evaluate(structure, [("Mine", 0)]).expected_quality == 2.0
    promise = taems.Commitment(label="c", task="Theirs", minimum_quality=3.0, deadline=8.0)
    assert taems.evaluate(structure, [("Mine", 0)], commitments=[promise]).expected_quality == 5.0
    too_late = promise.model_copy(update={"deadline": 12.0})
    assert taems.evaluate(structure, [("Mine", 0)], commitments=[too_late]).expected_quality == 2.0


def test_an_unvalidated_structure_with_a_cycle_or_unknown_child_is_refused() -> None:
    m = taems.Method(label="M", outcomes=(taems.Outcome(label="o", density=1.0),))
    cycle = taems.Structure(
        nodes=(
            taems.Task(label="T", subtasks=("U", "M")),
            taems.Task(label="U", subtasks=("T",)),
            m,
        )
    )
    with pytest.raises(taems.EvaluationError, match="cycle in subtasks"):
        taems.evaluate(cycle, [("M", 0)])
    ghost = taems.Structure(nodes=(taems.Task(label="T", subtasks=("Ghost",)), m))
    with pytest.raises(taems.EvaluationError, match="unknown subtask 'Ghost'"):
        taems.evaluate(ghost, [("M", 0)])


def test_an_unvalidated_structure_with_a_dangling_nle_is_refused() -> None:
    m = taems.Method(label="M", outcomes=(taems.Outcome(label="o", density=1.0),))
    dangling = taems.Structure(
        nodes=(taems.Task(label="T", subtasks=("M",)), m),
        interrelationships=(
            taems.Interrelationship(kind=taems.NleKind.ENABLES, label="e", source="X", target="M"),
        ),
    )
    with pytest.raises(taems.EvaluationError, match="enables 'e' names an unknown"):
        taems.evaluate(dangling, [("M", 0)])


def test_node_quality_covers_every_node_and_is_zero_where_nothing_ran() -> None:
    structure = taems.loads(
        task("Root", "q_sum", "Left", "Right")
        + task("Left", "q_max", "L1", group=False)
        + task("Right", "q_max", "R1", group=False)
        + method("L1", 2, 1)
        + method("R1", 3, 1)
    )
    result = taems.evaluate(structure, [("L1", 0)])
    assert len(result.node_quality) == 5
    assert set(result.node_quality) == {"Root", "Left", "Right", "L1", "R1"}
    assert result.node_quality["Right"] == D.point(0.0)
    assert result.node_quality["R1"] == D.point(0.0)
    assert result.node_quality["Root"] == D.point(2.0)
    with pytest.raises(KeyError):
        result.node_quality["Nowhere"]
