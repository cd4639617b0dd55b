"""Every QAF on a table of children: all executed in order, one not executed, out of order."""

import pytest

import taems
from tests.taems.corpus import Case, cases, method, task

# Children in listed order A, B, C with qualities 2, 5, 3, one time unit each.
CHILDREN = method("A", 2, 1) + method("B", 5, 1) + method("C", 3, 1)

IN_ORDER = (("A", 0.0), ("B", 1.0), ("C", 2.0))
B_MISSING = (("A", 0.0), ("C", 1.0))
OUT_OF_ORDER = (("C", 0.0), ("A", 1.0), ("B", 2.0))
ONLY_B = (("B", 0.0),)

TABLE = {
    #                  in order, B missing, out of order, only B
    "q_min": (2.0, 0.0, 2.0, 0.0),
    "q_max": (5.0, 3.0, 5.0, 5.0),
    "q_sum": (10.0, 5.0, 10.0, 5.0),
    "q_sum_all": (10.0, 0.0, 10.0, 0.0),
    "q_last": (3.0, 3.0, 5.0, 5.0),
    "q_seq_min": (2.0, 0.0, 0.0, 0.0),
    "q_seq_max": (5.0, 0.0, 0.0, 0.0),
    "q_seq_sum": (10.0, 0.0, 0.0, 0.0),
    "q_seq_last": (3.0, 0.0, 0.0, 0.0),
    "q_exactly_one": (0.0, 0.0, 0.0, 5.0),
}


def test_the_table_covers_all_ten_qafs() -> None:
    assert set(TABLE) == {q.value for q in taems.Qaf}


@pytest.mark.parametrize("qaf", sorted(TABLE))
@pytest.mark.parametrize(
    ("column", "schedule"),
    [(0, IN_ORDER), (1, B_MISSING), (2, OUT_OF_ORDER), (3, ONLY_B)],
    ids=["in-order", "b-missing", "out-of-order", "only-b"],
)
def test_qaf(qaf: str, column: int, schedule: tuple[tuple[str, float], ...]) -> None:
    structure = taems.loads(task("T", qaf, "A", "B", "C") + CHILDREN)
    result = taems.evaluate(structure, schedule)
    assert result.node_quality["T"] == taems.Distribution.point(TABLE[qaf][column])
    assert result.expected_quality == TABLE[qaf][column]


def test_weighting_factor_scales_a_child_inside_its_parent() -> None:
    text = task("T", "q_sum", "A", "B") + method("A", 2, 1, extra="(weighting_factor 3)")
    structure = taems.loads(text + method("B", 5, 1))
    result = taems.evaluate(structure, IN_ORDER[:2])
    assert result.node_quality["A"].expected == 2.0
    assert result.expected_quality == 3 * 2 + 5


def test_min_of_uncertain_children_is_the_distribution_of_the_minimum() -> None:
    text = (
        task("T", "q_min", "A", "B") + "(spec_method (label A) (agent A) (outcomes (o (density 1)"
        " (quality_distribution 0 0.5 4 0.5) (duration_distribution 1 1))))\n" + method("B", 2, 1)
    )
    result = taems.evaluate(taems.loads(text), [("A", 0), ("B", 1)])
    assert result.quality == taems.Distribution([(0.0, 0.5), (2.0, 0.5)])


def test_exactly_one_of_uncertain_children() -> None:
    uncertain = (
        "(spec_method (label {0}) (agent A) (outcomes (o (density 1)"
        " (quality_distribution 0 0.5 {1} 0.5) (duration_distribution 1 1))))\n"
    )
    text = (
        task("T", "q_exactly_one", "A", "B") + uncertain.format("A", 4) + uncertain.format("B", 6)
    )
    result = taems.evaluate(taems.loads(text), [("A", 0), ("B", 1)])
    # exactly A: 0.25 -> 4; exactly B: 0.25 -> 6; neither or both: 0.5 -> 0
    assert result.quality.isclose(taems.Distribution([(0.0, 0.5), (4.0, 0.25), (6.0, 0.25)]))


@pytest.mark.parametrize("case", cases(), ids=lambda c: c.name)
def test_corpus_case(case: Case) -> None:
    result = taems.evaluate(
        case.structure, case.schedule, root=case.root, commitments=case.commitments
    )
    assert result.expected_quality == pytest.approx(case.quality), case.why
    assert result.expected_cost == pytest.approx(case.cost), case.why
    assert result.expected_finish == pytest.approx(case.finish), case.why


def runs_as_written(case: Case, schedule: tuple[tuple[str, float], ...]) -> bool:
    """Whether every method starts exactly when scheduled and no enables leaves it at 0."""
    try:
        result = taems.evaluate(case.structure, schedule, commitments=case.commitments)
    except taems.EvaluationError:
        return False
    planned = dict(schedule)
    return all(
        r.start == taems.Distribution.point(planned[label]) and r.enabled > 0.0
        for label, r in result.methods.items()
    )


@pytest.mark.parametrize("case", [c for c in cases() if c.valid or c.invalid], ids=lambda c: c.name)
def test_corpus_valid_schedules_run_as_written_and_invalid_ones_do_not(case: Case) -> None:
    for schedule in case.valid:
        assert runs_as_written(case, schedule), schedule
    for schedule in case.invalid:
        assert not runs_as_written(case, schedule), schedule
