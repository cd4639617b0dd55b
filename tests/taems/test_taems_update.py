"""Dynamic update: add work to a live structure, learn outcomes, mark methods executed."""

import pytest

import taems
from taems.update import LiveStructure, add_node, empirical, learn_outcome, update_outcome
from tests.taems.corpus import SCENARIOS, method, task

D = taems.Distribution


def one_outcome(label: str, q: float, d: float, c: float, agent: str) -> taems.Method:
    outcome = taems.Outcome(
        label="default", density=1.0, quality=D.point(q), duration=D.point(d), cost=D.point(c)
    )
    return taems.Method(label=label, agent=agent, outcomes=(outcome,))


def test_helper_inserts_the_requested_task_and_its_loss_is_computed() -> None:
    """Police B inserts Help-Remove-Blockage-Team (as a real method of its own) and re-plans."""
    police = taems.load(SCENARIOS / "police.ttaems")
    b_view = taems.Structure(
        agents=police.agents,
        nodes=tuple(n for n in police.nodes if n.agent == "Police-B" and not n.is_nonlocal),
    )
    helping = add_node(
        b_view, one_outcome("Help-A", 0.0, 5.0, 5.0, "Police-B"), parent="Patrol-District"
    )
    assert helping.node("Patrol-District").subtasks[-1] == "Help-A"  # type: ignore[union-attr]
    assert helping.method("Help-A").supertasks == ("Patrol-District",)
    before = taems.evaluate(b_view, [("Patrol-South", 0), ("Patrol-North", 4)])
    after = taems.evaluate(helping, [("Help-A", 1), ("Patrol-North", 6), ("Patrol-South", 10)])
    assert 0.5 * (before.expected_quality - after.expected_quality) == 1.0
    assert b_view.index.methods.keys() == {"Patrol-South", "Patrol-North"}  # unchanged


def test_adding_under_an_unknown_parent_or_a_taken_label_fails() -> None:
    structure = taems.loads(task("T", "q_sum", "M") + method("M", 1, 1))
    with pytest.raises(taems.StructureError, match="parent 'Nope' is not a task"):
        add_node(structure, one_outcome("N", 1, 1, 1, "A"), parent="Nope")
    with pytest.raises(taems.StructureError, match="label used by two nodes"):
        add_node(structure, one_outcome("M", 1, 1, 1, "A"), parent="T")


def test_a_learned_duration_changes_the_evaluation() -> None:
    structure = taems.loads(task("T", "q_sum", "M") + method("M", 4, 5, extra="(deadline 6)"))
    assert taems.evaluate(structure, [("M", 0)]).expected_quality == 4.0
    learned = learn_outcome(structure, "M", duration=[5, 7, 7, 7])
    assert learned.method("M").duration == D([(5.0, 0.25), (7.0, 0.75)])
    result = taems.evaluate(learned, [("M", 0)])
    assert result.expected_quality == 1.0  # on time only when it takes 5
    assert result.expected_finish == 6.5


def test_update_outcome_replaces_only_what_is_given() -> None:
    structure = taems.loads(task("T", "q_sum", "M") + method("M", 4, 5, 2))
    updated = update_outcome(structure, "M", "default", quality=D([(0, 0.5), (8, 0.5)]))
    assert updated.method("M").quality.expected == 4.0
    assert updated.method("M").cost == D.point(2.0)
    with pytest.raises(taems.StructureError, match="no outcome 'other'"):
        update_outcome(structure, "M", "other", quality=D.point(1))


def test_empirical_distribution_of_samples() -> None:
    assert empirical([2, 2, 4, 2]) == D([(2.0, 0.75), (4.0, 0.25)])
    with pytest.raises(taems.DistributionError):
        empirical([])


def test_live_structure_marks_executed_methods_and_re_evaluates_the_rest() -> None:
    structure = taems.loads(
        task("T", "q_sum", "M1", "M2")
        + method("M1", 4, 2)
        + method("M2", 3, 2, extra="(deadline 6)")
    )
    live = LiveStructure(structure)
    planned = live.evaluate([("M1", 0), ("M2", 2)])
    assert planned.expected_quality == 7.0
    # M1 ran long and poorly: M2 now starts at 5 and misses its deadline.
    live = live.mark_executed("M1", taems.Observed(start=0, quality=1, cost=1, duration=5))
    replanned = live.evaluate([("M2", 2)])
    assert replanned.methods["M2"].start == D.point(5.0)
    assert replanned.expected_quality == 1.0
    with pytest.raises(taems.EvaluationError):
        live.mark_executed("Nope", taems.Observed(0, 0, 0, 0))


def test_live_structure_adds_work_and_commitments() -> None:
    live = LiveStructure(taems.load(SCENARIOS / "police.ttaems"))
    promise = taems.Commitment(label="help", task="Help-Remove-Blockage-Team", deadline=6.0)
    live = live.add_commitment(promise)
    team = live.evaluate(
        [("Move-To-Blockage", 0), ("Remove-Blockage-Team", 1)], root="Clear-Blockage"
    )
    assert team.expected_quality == 11.0
    live = live.add_node(one_outcome("Report", 2, 1, 1, "Police-A"), parent="Clear-Blockage")
    assert live.structure.node("Clear-Blockage").subtasks[-1] == "Report"  # type: ignore[union-attr]


def test_model_copy_rebuilds_cached_index_and_marginals() -> None:
    structure = taems.loads(task("T", "q_sum", "M") + method("M", 4, 5))
    assert "M" in structure.index.methods
    old = structure.method("M")
    assert old.quality == D.point(4.0)
    changed = old.model_copy(
        update={"outcomes": (old.outcomes[0].model_copy(update={"quality": D.point(9.0)}),)}
    )
    assert changed.quality == D.point(9.0)
    copy = structure.model_copy(update={"nodes": (structure.nodes[0], changed)})
    assert copy.method("M").quality == D.point(9.0)
    assert structure.method("M").quality == D.point(4.0)
