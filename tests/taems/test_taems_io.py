"""The TTAEMS reader and writer: syntax, errors with positions, validation, round trips."""

from pathlib import Path

import pytest

import taems
from taems.io import dumps_json, dumps_toml, load_any, loads_json, loads_toml
from taems.io._sexpr import Node, Text, flat_field, read_fast, read_located
from tests.taems.corpus import SCENARIOS, Case, cases, method, task

SHIPPED = sorted(SCENARIOS.glob("*.ttaems"))


def test_scenarios_ship_the_police_and_rescue_structures() -> None:
    assert {p.name for p in SHIPPED} >= {"police.ttaems", "rescue.ttaems"}


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_files_round_trip_through_every_format(path: Path) -> None:
    structure = taems.load(path)
    assert taems.loads(taems.dumps(structure)) == structure
    assert loads_toml(dumps_toml(structure)) == structure
    assert loads_json(dumps_json(structure)) == structure


@pytest.mark.parametrize("case", cases(), ids=lambda c: c.name)
def test_corpus_structures_round_trip(case: Case) -> None:
    structure = case.structure
    assert taems.loads(taems.dumps(structure)) == structure


def test_load_any_picks_the_format_by_suffix(tmp_path: Path) -> None:
    structure = taems.load(SCENARIOS / "police.ttaems")
    (tmp_path / "p.toml").write_text(dumps_toml(structure))
    (tmp_path / "p.json").write_text(dumps_json(structure))
    assert load_any(tmp_path / "p.toml") == structure
    assert load_any(tmp_path / "p.json") == structure


def test_keywords_are_case_insensitive_fields_unordered_and_comments_ignored() -> None:
    text = """
    ; a comment line
    (SPEC_TASK_GROUP (QAF Q_MAX) (Subtasks M) (Label T)) ; trailing comment
    (spec_method (outcomes (o (Cost_Distribution 2 1) (density 1)
        (quality_distribution 3 1) (duration_distribution 1 1)))
      (label M))
    """
    structure = taems.loads(text)
    assert structure.node("T") == taems.Task(
        label="T", is_group=True, subtasks=("M",), qaf=taems.Qaf.Q_MAX
    )
    assert structure.method("M").cost == taems.Distribution.point(2.0)


def test_every_spec_kind_is_read() -> None:
    text = (
        "(spec_agent (label A))\n"
        + task("T", "q_sum", "M", "N")
        + method("M", 1, 1)
        + method("N", 1, 1)
        + "(spec_disables (label d) (agent A) (from M) (to N) (delay 1 1))\n"
        "(spec_hinders (label h) (from M) (to N) (quality_power 0.5 1))\n"
        "(spec_limits (label l) (from R) (to N) (duration_power 1 1))\n"
        "(spec_consumes (label c) (from M) (to R) (consumes 2 1) (model per_time_click))\n"
        "(spec_produces (label p) (from N) (to R) (amount 1 1) (model duration_independent))\n"
        "(spec_consumable_resource (label R) (agent A) (state 5) (depleted_at 0)"
        " (overloaded_at 9))\n"
        "(spec_non_consumable_resource (label B) (state 3))\n"
        "(spec_commitment (label k) (type do) (from_agent A) (to_agent B) (task T)"
        " (importance 1) (minimum_quality 2) (earliest_start_time 1) (deadline 9))\n"
        "(spec_nonlocal_commitment (label k2) (type dont) (task M))\n"
        "(spec_schedule (label s) (agent A) (schedule_elements (M (start_time 0))))\n"
        "(spec_evaluation_criteria (label e) (agent A) (quality_weight 0.5)"
        " (cost_weight 0.1) (duration_weight 0.4))\n"
        '(spec_attributes (label M) (colour "dark red") (weight 3))\n'
    )
    s = taems.loads(text)
    assert [n.kind for n in s.interrelationships] == [
        taems.NleKind.DISABLES,
        taems.NleKind.HINDERS,
        taems.NleKind.LIMITS,
        taems.NleKind.CONSUMES,
        taems.NleKind.PRODUCES,
    ]
    assert s.interrelationships[3].amount == taems.Distribution.point(2.0)
    assert s.interrelationships[3].model is taems.ResourceModel.PER_TIME_UNIT
    assert [r.consumable for r in s.resources] == [True, False]
    assert s.resources[0].overloaded_at == 9.0
    assert s.commitments[0].type is taems.CommitmentType.DO and not s.commitments[0].received
    assert s.commitments[1].received
    assert s.schedules[0].pairs() == (("M", 0.0),)
    assert s.criteria[0].duration_weight == 0.4
    assert s.attributes[0].values == (("colour", "dark red"), ("weight", 3.0))
    assert taems.loads(taems.dumps(s)) == s


# -- parse errors: file, line, column, spec, expected ------------------------------------

PARSE_ERRORS = [
    ("(spec_task (label T)\n (qaf q_mux))", 2, 2, "spec_task", "a QAF"),
    ("(spec_task (label T) (colour red))", 1, 23, "spec_task", "one of the fields"),
    ("(spec_method (label M)\n\n  (outcomes (o (density x))))", 3, 25, "spec_method", "a number"),
    (
        "(spec_method (label M) (outcomes (o (quality_distribution 1 0.5))))",
        1,
        37,
        "spec_method",
        "a distribution",
    ),
    ("(spec_enables (label e) (to B))", 1, 1, "spec_enables", "a (from ID) field"),
    ("(spec_task (label T) (label U))", 1, 23, "spec_task", "label at most once"),
    ("(spec_tusk (label T))", 1, 2, "", "one of spec_agent"),
    ("(spec_task (label T)", 1, 21, "", "')' closing the '(' at <t>:1:1"),
    ("(spec_task (label T)))", 1, 22, "", "'(' or end of file"),
    ("label", 1, 1, "", "'(' starting a spec"),
    ('(spec_agent (label "A))', 1, 20, "", "a closing '\"'"),
    (
        "(spec_evaluation_criteria (label c) (cost_weight 1) (quality_weight 1))",
        1,
        53,
        "spec_evaluation_criteria",
        "fields in the order",
    ),
    ("(spec_task (label T) (nonlocal yes))", 1, 22, "spec_task", "(nonlocal) with no value"),
    ("(spec_method (label M) (deadline inf))", 1, 34, "spec_method", "a finite number"),
]


@pytest.mark.parametrize(("text", "line", "column", "spec", "expected"), PARSE_ERRORS)
def test_parse_error_names_file_line_column_spec_and_expectation(
    text: str, line: int, column: int, spec: str, expected: str
) -> None:
    with pytest.raises(taems.ParseError) as caught:
        taems.loads(text, file="<t>")
    error = caught.value
    assert (error.location.file, error.location.line, error.location.column) == (
        "<t>",
        line,
        column,
    ), str(error)
    assert error.spec == spec
    assert expected in error.expected
    assert str(error).startswith(f"<t>:{line}:{column}:")


def test_load_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "bad.ttaems"
    path.write_text("(spec_task (label T) (qaf nope))\n")
    with pytest.raises(taems.ParseError, match=r"bad\.ttaems:1:22: in spec_task expected a QAF"):
        taems.load(path)


# -- structural validation ---------------------------------------------------------------

STRUCTURE_ERRORS = [
    (task("T", "q_sum", "M", "Ghost") + method("M", 1, 1), "unknown subtask 'Ghost'", 1),
    (
        task("T", "q_sum", "U") + task("U", "q_sum", "T", group=False),
        "cycle in subtasks: T -> U -> T",
        2,
    ),
    (task("T", "q_sum", "M") + "(spec_method (label M))\n", "needs at least one outcome", 2),
    (
        task("T", "q_sum", "M")
        + method("M", 1, 1)
        + "(spec_enables (label e) (from M) (to Nowhere))\n",
        "to 'Nowhere' is not a known node",
        3,
    ),
    (
        task("T", "q_sum", "M")
        + "(spec_method (label M) (outcomes (a (density 0.5)) (b (density 0.4))))\n",
        "outcome densities sum to 0.9",
        2,
    ),
    (task("T", "q_sum", "M") + method("M", 1, 1) + method("M", 2, 2), "label used by two", 3),
    (
        task("T", "q_sum", "M")
        + method("M", 1, 1)
        + "(spec_facilitates (label f) (from M) (to M))\n",
        "needs a quality, duration or cost power",
        3,
    ),
    (
        task("T", "q_sum", "M")
        + method("M", 1, 1)
        + "(spec_limits (label l) (from M) (to M) (quality_power 1 1))\n",
        "from 'M' is not a known resource",
        3,
    ),
    (
        task("T", "q_sum", "M") + method("M", 1, 1) + "(spec_commitment (label c) (task X))\n",
        "task 'X' is not a known node",
        3,
    ),
]


@pytest.mark.parametrize(("text", "message", "line"), STRUCTURE_ERRORS)
def test_structural_errors_are_reported_with_their_line(text: str, message: str, line: int) -> None:
    with pytest.raises(taems.StructureError) as caught:
        taems.loads(text, file="<s>")
    issues = caught.value.issues
    matching = [i for i in issues if message in i.message]
    assert matching, [str(i) for i in issues]
    assert matching[0].location is not None
    assert (matching[0].location.file, matching[0].location.line) == ("<s>", line)


def test_validation_reports_every_problem_at_once() -> None:
    text = task("T", "q_sum", "A", "B") + "(spec_method (label A))\n"
    issues = taems.validate(taems.parse(text).structure)
    assert [i.message for i in issues] == [
        "unknown subtask 'B'",
        "a method needs at least one outcome",
    ]


def test_toml_unknown_field_is_an_error_with_its_line() -> None:
    text = '[[nodes]]\nkind = "method"\nlabel = "M"\ncolour = "red"\n'
    with pytest.raises(taems.ParseError) as caught:
        loads_toml(text, file="x.toml")
    assert (caught.value.location.line, caught.value.location.column) == (4, 1)
    assert "nodes.0.method.colour" in caught.value.spec
    assert "extra inputs are not permitted" in caught.value.expected


def test_malformed_toml_and_json_give_their_position() -> None:
    with pytest.raises(taems.ParseError, match=r"x\.toml:2:"):
        loads_toml("[[nodes]]\nlabel = \n", file="x.toml")
    with pytest.raises(taems.ParseError, match=r"x\.json:1:12"):
        loads_json('{"nodes": [}', file="x.json")


def test_json_structural_error_is_a_structure_error() -> None:
    text = '{"nodes": [{"kind": "task", "label": "T", "subtasks": ["Ghost"]}]}'
    with pytest.raises(taems.StructureError, match="unknown subtask 'Ghost'"):
        loads_json(text)


def expanded(node: Node) -> Node:
    """A fast-reader tree with its one-string fields split back into lists."""
    flat = flat_field(node)
    if flat is not None:
        return flat
    if isinstance(node, list):
        return [expanded(child) for child in node]
    return node


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_fast_and_located_readers_build_the_same_tree(path: Path) -> None:
    text = path.read_text()
    fast = read_fast(text)
    assert fast is not None
    assert [expanded(spec) for spec in fast] == read_located(Text(text, path.name))


def test_the_fast_reader_declines_what_it_cannot_carry() -> None:
    assert read_fast('(spec_agent (label "A B"))') is None
    assert read_fast("(spec_agent (label {A}))") is None
    assert read_fast("(spec_agent (label A)") is None
    assert read_fast("(a) b") is None
    fast = read_fast("(a ()\n  (b c)) ; (d")
    assert fast is not None
    assert [expanded(spec) for spec in fast] == [["a", [], ["b", "c"]]]


def test_readme_taems_example_runs_as_written(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(SCENARIOS.parent)
    readme = (SCENARIOS.parent / "README.md").read_text()
    section = readme.split("## TAEMS", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    exec(compile(code, "README.md", "exec"), {})  # noqa: S102 - our own documentation
    assert capsys.readouterr().out.splitlines()[0] == "11.0 6.0 6.0"


def test_json_field_error_points_at_the_field_of_its_entry() -> None:
    structure = taems.load(SCENARIOS / "police.ttaems")
    text = dumps_json(structure).replace('"q_max"', '"q_mux"')
    with pytest.raises(taems.ParseError) as caught:
        loads_json(text, file="p.json")
    line = text.splitlines()[caught.value.location.line - 1]
    assert '"qaf": "q_mux"' in line


def test_deep_nesting_is_a_parse_error_not_a_crash() -> None:
    text = "(spec_task (label T) " + "(" * 5000 + ")" * 5000 + ")"
    with pytest.raises(taems.ParseError, match="1:23: in spec_task expected a field name"):
        taems.loads(text)


def test_deeply_nested_toml_and_json_are_parse_errors() -> None:
    with pytest.raises(taems.ParseError, match="nested too deeply"):
        loads_json("[" * 100_000 + "]" * 100_000)
    with pytest.raises(taems.ParseError, match="nested too deeply"):
        loads_toml("a = " + "[" * 100_000 + "]" * 100_000)
