"""NLEs follow their source's quality over time, judged at the target's start.

``../shared/TAEMS.md`` section 3: an NLE is active once its source's quality is > 0
(after ``delay``) and inactive again if that quality returns to 0. A method's own
quality never drops, but a task's can: ``q_exactly_one`` once a second child has
quality, ``q_last`` once a child with quality 0 finishes last. ``q_min``,
``q_sum_all`` and ``q_seq_*`` have quality only once every child has finished.
"""

import pytest
from hypothesis import example, given
from hypothesis import strategies as st

import taems
from tests.taems.corpus import method, task

D = taems.Distribution

POWERS = "(quality_power 0.5 1) (duration_power 0.5 1) (cost_power 0.5 1)"


def source_case(
    qaf: str,
    kind: str,
    *,
    qualities: tuple[float, float] = (5.0, 3.0),
    second_duration: str = "1 1",
    extra: str = "",
    target_agent: str = "B",
) -> taems.Structure:
    """Task Src (qaf over S1, S2, agent A, d 1 each) -> Target (agent B, q 4, d 2, c 2)."""
    first, second = qualities
    return taems.loads(
        task("Root", "q_sum", "Src", "Target", "Busy")
        + task("Src", qaf, "S1", "S2", group=False)
        + method("S1", first, 1, agent="A")
        + "(spec_method (label S2) (agent A) (outcomes (o (density 1)"
        f" (quality_distribution {second} 1) (duration_distribution {second_duration})"
        " (cost_distribution 1 1))))\n"
        + method("Target", 4, 2, 2, agent=target_agent)
        + method("Busy", 1, 3, agent=target_agent)
        + f"(spec_{kind} (label nle) (from Src) (to Target) {extra})\n"
    )


def target_at(
    structure: taems.Structure, start: float, *, second: bool = True
) -> taems.MethodResult:
    schedule = [("S1", 0.0), ("Target", start)]
    if second:
        schedule.append(("S2", 1.0))  # finishes at 2
    return taems.evaluate(structure, schedule).methods["Target"]


# -- q_exactly_one: quality returns to 0 once a second child has quality -------------------


def test_enables_from_q_exactly_one_is_off_again_once_a_second_child_has_quality() -> None:
    structure = source_case("q_exactly_one", "enables")
    assert target_at(structure, 1.5).quality == D.point(4.0)  # only S1 has finished
    late = target_at(structure, 3.0)  # S1 and S2 both have quality: source back to 0
    assert late.quality == D.point(0.0)
    assert late.enabled == 0.0
    assert late.active == ()
    assert (late.cost, late.duration) == (D.point(2.0), D.point(2.0))  # it still runs


def test_disables_from_q_exactly_one_lapses_once_a_second_child_has_quality() -> None:
    structure = source_case("q_exactly_one", "disables")
    assert target_at(structure, 1.5).quality == D.point(0.0)
    lapsed = target_at(structure, 3.0)
    assert lapsed.quality == D.point(4.0)
    assert lapsed.active == ()


@pytest.mark.parametrize(
    ("kind", "active"),
    [
        ("facilitates", (D.point(6.0), D.point(1.0), D.point(1.0))),
        ("hinders", (D.point(2.0), D.point(3.0), D.point(3.0))),
    ],
)
def test_soft_nles_from_q_exactly_one_lapse_once_a_second_child_has_quality(
    kind: str, active: tuple[taems.Distribution, ...]
) -> None:
    # A source with only S1 done (quality 5 of a maximum of 5) gives r = 1.
    structure = source_case("q_exactly_one", kind, extra=POWERS, qualities=(5.0, 5.0))
    early = target_at(structure, 1.5)
    assert (early.quality, early.duration, early.cost) == active
    lapsed = target_at(structure, 3.0)
    assert (lapsed.quality, lapsed.duration, lapsed.cost) == (
        D.point(4.0),
        D.point(2.0),
        D.point(2.0),
    )
    assert lapsed.active == ()


def test_a_second_child_with_quality_0_keeps_q_exactly_one_active() -> None:
    structure = source_case("q_exactly_one", "enables", qualities=(5.0, 0.0))
    assert target_at(structure, 3.0).quality == D.point(4.0)


def test_a_second_child_that_may_not_have_finished_mixes_activation() -> None:
    # S2 takes 1 or 3 (finishes at 2 or 4): at 3 it has finished with probability 0.5.
    structure = source_case("q_exactly_one", "enables", second_duration="1 0.5 3 0.5")
    result = target_at(structure, 3.0)
    assert result.enabled == pytest.approx(0.5)
    assert result.quality.isclose(D([(0.0, 0.5), (4.0, 0.5)]))


def test_the_delay_shows_the_source_as_it_was_a_delay_earlier() -> None:
    # With delay 2 the target at 3 sees the source at 1 (S1 done), at 4 it sees 2.
    structure = source_case("q_exactly_one", "enables", extra="(delay 2 1)")
    assert target_at(structure, 3.0).quality == D.point(4.0)
    assert target_at(structure, 4.0).quality == D.point(0.0)


def test_a_target_pushed_past_its_scheduled_start_sees_sources_that_finished_meanwhile() -> None:
    # Target is scheduled at 1.5, before S2 (scheduled 1.6, finishing 2.6), but its
    # agent is busy until 3: at its actual start both children have quality.
    structure = source_case("q_exactly_one", "enables")
    schedule = [("S1", 0.0), ("Busy", 0.0), ("Target", 1.5), ("S2", 1.6)]
    result = taems.evaluate(structure, schedule).methods["Target"]
    assert result.start == D.point(3.0)
    assert result.quality == D.point(0.0)
    alone = taems.evaluate(structure, [("S1", 0.0), ("Target", 1.5), ("S2", 1.6)])
    assert alone.methods["Target"].quality == D.point(4.0)


def test_a_task_above_q_exactly_one_returns_to_0_with_it() -> None:
    text = (
        task("Root", "q_sum", "Above", "Target")
        + task("Above", "q_max", "Src", group=False)
        + task("Src", "q_exactly_one", "S1", "S2", group=False)
        + method("S1", 5, 1, agent="A")
        + method("S2", 3, 1, agent="A")
        + method("Target", 4, 2, agent="B")
        + "(spec_enables (label nle) (from Above) (to Target))\n"
    )
    structure = taems.loads(text)
    assert target_at(structure, 1.5).quality == D.point(4.0)
    assert target_at(structure, 3.0).quality == D.point(0.0)


# -- q_last: the child that finished last by the target's start ---------------------------


def test_enables_from_q_last_follows_the_child_that_finished_last() -> None:
    structure = source_case("q_last", "enables", qualities=(5.0, 0.0))
    assert target_at(structure, 1.5).quality == D.point(4.0)  # S2 not finished: S1 is last
    assert target_at(structure, 3.0).quality == D.point(0.0)  # S2 (quality 0) is last


def test_disables_from_q_last_lapses_when_a_child_with_quality_0_finishes_last() -> None:
    structure = source_case("q_last", "disables", qualities=(5.0, 0.0))
    assert target_at(structure, 1.5).quality == D.point(0.0)
    assert target_at(structure, 3.0).quality == D.point(4.0)


# -- QAFs that need every child: inactive until all have finished --------------------------


@pytest.mark.parametrize("qaf", ["q_min", "q_sum_all", "q_seq_sum", "q_seq_min", "q_seq_last"])
def test_a_source_needing_every_child_enables_only_once_all_have_finished(qaf: str) -> None:
    structure = source_case(qaf, "enables")
    assert target_at(structure, 1.5).quality == D.point(0.0)  # S2 still running
    assert target_at(structure, 3.0).quality == D.point(4.0)


@pytest.mark.parametrize(("qaf", "early"), [("q_sum_all", 4.0), ("q_seq_sum", 4.0), ("q_sum", 5.0)])
def test_facilitates_from_a_sum_counts_what_has_finished(qaf: str, early: float) -> None:
    # S1 and S2 both have quality 5 (maximum 10); at 1.5 only S1 has finished, so
    # r is 0 for the QAFs needing both and 0.5 for q_sum; at 3, r = 1 for all.
    structure = source_case(qaf, "facilitates", extra=POWERS, qualities=(5.0, 5.0))
    assert target_at(structure, 1.5).quality == D.point(early)
    assert target_at(structure, 3.0).quality == D.point(6.0)


def test_final_node_qualities_are_unchanged_by_what_a_target_saw() -> None:
    structure = source_case("q_exactly_one", "enables")
    result = taems.evaluate(structure, [("S1", 0.0), ("Target", 1.5), ("S2", 1.0)])
    assert result.node_quality["Src"] == D.point(0.0)
    assert result.methods["Target"].quality == D.point(4.0)


@given(
    qaf=st.sampled_from([q.value for q in taems.Qaf]),
    children=st.lists(
        st.tuples(st.integers(0, 3), st.integers(1, 3), st.integers(0, 6)), min_size=1, max_size=3
    ),
    now=st.integers(0, 24).map(lambda t: t / 2),
    kind=st.sampled_from(["enables", "disables"]),
)
@example(qaf="q_sum_all", children=[(1, 1, 0), (1, 3, 0)], now=2.0, kind="enables")
@example(qaf="q_last", children=[(2, 1, 0), (0, 3, 0)], now=2.0, kind="enables")
@example(qaf="q_exactly_one", children=[(1, 1, 0), (1, 1, 1)], now=2.0, kind="disables")
def test_a_hard_nle_sees_the_source_as_the_schedule_so_far_leaves_it(
    qaf: str, children: list[tuple[int, int, int]], now: float, kind: str
) -> None:
    """At the target's start the source is what the methods finished by then make it.

    That is the source's quality in the schedule cut at the target's start. Each child
    gets its own agent and a start, so children overlap or not at random.
    """
    labels = [f"S{i}" for i in range(len(children))]
    text = task("Root", "q_sum", "Src", "Target") + task("Src", qaf, *labels, group=False)
    schedule = []
    finished = []
    for i, (quality, duration, start) in enumerate(children):
        text += method(labels[i], quality, duration, agent=f"A{i}")
        schedule.append((labels[i], float(start)))
        if start + duration <= now:
            finished.append((labels[i], float(start)))
    text += (
        method("Target", 4, 1, agent="B") + f"(spec_{kind} (label nle) (from Src) (to Target))\n"
    )
    structure = taems.loads(text)
    so_far = taems.evaluate(structure, finished).node_quality["Src"]
    seen = taems.evaluate(structure, [*schedule, ("Target", now)]).methods["Target"]
    active = so_far.probability_positive() > 0.0
    assert seen.quality == D.point(4.0 if active == (kind == "enables") else 0.0)


# -- limits: active while the resource is out of bounds -----------------------------------


def test_limits_lapses_once_the_resource_is_back_within_bounds() -> None:
    text = (
        task("Root", "q_sum", "Consumer", "Refuel", "Victim")
        + method("Consumer", 1, 1, agent="A")
        + method("Refuel", 0, 1, agent="C")
        + method("Victim", 6, 1, 2, agent="B")
        + "(spec_consumable_resource (label R) (state 10) (depleted_at 0))\n"
        + "(spec_consumes (label use) (from Consumer) (to R) (amount 11 1)"
        " (model duration_independent))\n"
        + "(spec_produces (label refill) (from Refuel) (to R) (amount 5 1)"
        " (model duration_independent))\n"
        + "(spec_limits (label lim) (from R) (to Victim) (quality_power 0.5 1))\n"
    )
    structure = taems.loads(text)

    def victim(start: float) -> taems.MethodResult:
        schedule = [("Consumer", 0.0), ("Refuel", 2.0), ("Victim", start)]
        return taems.evaluate(structure, schedule).methods["Victim"]

    assert (victim(0.5).quality, victim(0.5).active) == (D.point(3.0), ("lim",))  # level -1
    assert (victim(2.5).quality, victim(2.5).active) == (D.point(6.0), ())  # level 4
