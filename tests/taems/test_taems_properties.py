"""Property tests: distribution laws, QAF bounds, and round trips over random structures."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st

import taems
from taems.io import dumps_json, dumps_toml, loads_json, loads_toml
from tests.taems.corpus import SCENARIOS
from tests.taems.strategies import distributions, structures

D = taems.Distribution


def normalised(d: D) -> bool:
    return abs(sum(d.probabilities) - 1.0) <= taems.PROBABILITY_TOLERANCE and all(
        p > 0 for p in d.probabilities
    )


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(distributions(), distributions())
def test_joint_sum_of_independent_distributions_has_the_sum_of_the_means(a: D, b: D) -> None:
    total = a + b
    assert math.isclose(total.expected, a.expected + b.expected, rel_tol=1e-9, abs_tol=1e-6)
    assert normalised(total)


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(st.lists(distributions(size=4), min_size=2, max_size=12))
def test_long_sums_stay_bounded_normalised_and_keep_the_mean(parts: list[D]) -> None:
    total = D.point(0.0)
    for part in parts:
        total = total + part
    assert len(total) <= taems.MAX_SUPPORT
    assert normalised(total)
    expected = math.fsum(p.expected for p in parts)
    assert math.isclose(total.expected, expected, rel_tol=1e-9, abs_tol=1e-3)
    assert total.min >= math.fsum(p.min for p in parts) - 1e-6
    assert total.max <= math.fsum(p.max for p in parts) + 1e-6


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(distributions(), distributions())
def test_max_and_min_bound_each_other_and_stay_normalised(a: D, b: D) -> None:
    high, low = a.maximum(b), a.minimum(b)
    assert normalised(high) and normalised(low)
    assert high.expected >= max(a.expected, b.expected) - 1e-6
    assert low.expected <= min(a.expected, b.expected) + 1e-6
    # max + min = a + b for every pair of outcomes, so their means add up
    assert math.isclose(high.expected + low.expected, a.expected + b.expected, abs_tol=1e-3)


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(distributions(), st.floats(min_value=0.0, max_value=100.0))
def test_scaling_scales_the_mean(a: D, factor: float) -> None:
    assert math.isclose(a.scale(factor).expected, factor * a.expected, rel_tol=1e-9, abs_tol=1e-6)


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(distributions(), distributions(), st.floats(min_value=0.01, max_value=0.99))
def test_mixture_mean_is_the_weighted_mean(a: D, b: D, w: float) -> None:
    mixed = D.mixture(((w, a), (1 - w, b)))
    assert normalised(mixed)
    assert math.isclose(
        mixed.expected, w * a.expected + (1 - w) * b.expected, rel_tol=1e-9, abs_tol=1e-6
    )


@settings(deadline=None)  # a loaded machine must not fail a test on time
@given(st.lists(st.floats(min_value=0.0, max_value=1.0), min_size=1, max_size=5))
def test_probabilities_must_sum_to_one(probabilities: list[float]) -> None:
    pairs = [(float(i), p) for i, p in enumerate(probabilities)]
    if abs(sum(probabilities) - 1.0) > taems.PROBABILITY_TOLERANCE:
        try:
            D(pairs)
        except taems.DistributionError as error:
            assert "sum to" in str(error)
        else:
            raise AssertionError("accepted probabilities not summing to 1")
    else:
        assert normalised(D(pairs))


@settings(max_examples=60, deadline=None)
@given(structures())
def test_random_structures_round_trip_through_ttaems_toml_and_json(
    structure: taems.Structure,
) -> None:
    assert taems.validate(structure) == ()
    assert taems.loads(taems.dumps(structure)) == structure
    assert loads_toml(dumps_toml(structure)) == structure
    assert loads_json(dumps_json(structure)) == structure


@settings(max_examples=60, deadline=None)
@given(structures(), st.data())
def test_qaf_quality_is_bounded_by_the_children(
    structure: taems.Structure, data: st.DataObject
) -> None:
    methods = [m for m in structure.index.methods.values() if not m.is_nonlocal]
    chosen = data.draw(st.lists(st.sampled_from(methods), unique=True, max_size=len(methods)))
    starts = data.draw(st.lists(st.floats(0, 50), min_size=len(chosen), max_size=len(chosen)))
    result = taems.evaluate(structure, [(m.label, s) for m, s in zip(chosen, starts, strict=True)])
    for node in structure.nodes:
        quality = result.node_quality[node.label]
        assert normalised(quality)
        assert quality.min >= -1e-9
        if isinstance(node, taems.Task) and not node.is_nonlocal:
            children = [
                result.node_quality[c].scale(structure.node(c).weighting_factor)
                for c in node.subtasks
            ]
            bound = sum(c.max for c in children)
            assert quality.max <= bound + 1e-6
            if node.qaf not in (taems.Qaf.Q_SUM, taems.Qaf.Q_SUM_ALL, taems.Qaf.Q_SEQ_SUM):
                assert quality.max <= max(c.max for c in children) + 1e-6
    assert normalised(result.cost) and normalised(result.duration)
    assert result.expected_duration >= -1e-9


@settings(max_examples=40, deadline=None)
@given(structures())
def test_adding_a_method_to_a_sum_never_lowers_its_quality(structure: taems.Structure) -> None:
    sums = [
        n
        for n in structure.nodes
        if isinstance(n, taems.Task) and n.qaf is taems.Qaf.Q_SUM and not n.is_nonlocal
    ]
    methods = [
        m.label
        for m in structure.index.methods.values()
        if not m.is_nonlocal and not structure.index.into.get(m.label)
    ]
    for node in sums:
        below = [c for c in node.subtasks if c in methods]
        if len(below) < 2:
            continue
        first = taems.evaluate(structure, [(below[0], 0.0)])
        both = taems.evaluate(structure, [(below[0], 0.0), (below[1], 0.0)])
        assert (
            both.node_quality[node.label].expected >= first.node_quality[node.label].expected - 1e-9
        )


_POLICE_TEXT = (SCENARIOS / "police.ttaems").read_text()


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet='()"; \nabqx0.1-_', max_size=80))
def test_arbitrary_text_parses_or_raises_a_taems_error(text: str) -> None:
    try:
        taems.loads(text)
    except (taems.ParseError, taems.StructureError):
        pass


@settings(max_examples=100, deadline=None)
@given(st.integers(min_value=0, max_value=len(_POLICE_TEXT) - 1), st.integers(1, 5))
def test_a_damaged_file_parses_or_raises_a_located_error(start: int, length: int) -> None:
    damaged = _POLICE_TEXT[:start] + _POLICE_TEXT[start + length :]
    try:
        taems.loads(damaged, file="police.ttaems")
    except taems.ParseError as error:
        assert error.location.file == "police.ttaems"
        assert 1 <= error.location.line <= damaged.count("\n") + 1
    except taems.StructureError as error:
        assert all(issue.location is not None for issue in error.issues), str(error)


def test_structures_are_hashable_values_whatever_was_cached() -> None:
    a = taems.load(SCENARIOS / "police.ttaems")
    b = taems.load(SCENARIOS / "police.ttaems")
    a.index.window("Patrol-South")
    assert a.method("Move-To-Blockage").quality.expected == 1.0
    assert a == b and hash(a) == hash(b)


_TOKENS = [
    "(",
    "(",
    "(",
    ")",
    ")",
    ")",
    "spec_task_group",
    "spec_task",
    "spec_method",
    "spec_enables",
    "spec_facilitates",
    "spec_consumes",
    "spec_consumable_resource",
    "spec_commitment",
    "spec_schedule",
    "spec_attributes",
    "spec_evaluation_criteria",
    "label",
    "agent",
    "subtasks",
    "qaf",
    "q_max",
    "q_seq_sum",
    "outcomes",
    "density",
    "quality_distribution",
    "duration_distribution",
    "nonlocal",
    "from",
    "to",
    "amount",
    "task",
    "deadline",
    "schedule_elements",
    "start_time",
    "quality_weight",
    "A",
    "B",
    "o",
    "1",
    "0.5",
    "-2",
    "x",
]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(_TOKENS), max_size=40))
def test_token_soup_parses_or_raises_a_taems_error(tokens: list[str]) -> None:
    try:
        structure = taems.loads(" ".join(tokens))
    except (taems.ParseError, taems.StructureError):
        return
    assert taems.loads(taems.dumps(structure)) == structure


@settings(max_examples=60, deadline=None)
@given(structures())
def test_fast_and_located_readers_agree_on_printed_structures(structure: taems.Structure) -> None:
    from taems.io._sexpr import Text, read_fast, read_located
    from tests.taems.test_taems_io import expanded

    text = taems.dumps(structure)
    fast = read_fast(text)
    located = read_located(Text(text, "<dumped>"))
    if fast is None:
        assert '"' in text  # only quoted labels send a printed file to the located reader
    else:
        assert [expanded(spec) for spec in fast] == located
