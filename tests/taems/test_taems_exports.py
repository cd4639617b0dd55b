"""The public surface of ``taems`` is pinned: changing it is a decision, not an accident."""

import taems
import taems.io
import taems.update


def test_taems_exports() -> None:
    assert sorted(taems.__all__) == sorted(
        [
            "MAX_SUPPORT",
            "PROBABILITY_TOLERANCE",
            "Agent",
            "Attributes",
            "Commitment",
            "CommitmentType",
            "Distribution",
            "DistributionError",
            "Evaluation",
            "EvaluationCriteria",
            "EvaluationError",
            "Interrelationship",
            "Location",
            "Method",
            "MethodResult",
            "NleKind",
            "Node",
            "Observed",
            "Outcome",
            "ParseError",
            "Qaf",
            "Resource",
            "ResourceModel",
            "ScheduleElement",
            "ScheduleSpec",
            "Structure",
            "StructureError",
            "StructureIndex",
            "StructureIssue",
            "Task",
            "TaemsError",
            "dumps",
            "evaluate",
            "load",
            "loads",
            "parse",
            "validate",
        ]
    )
    for name in taems.__all__:
        assert hasattr(taems, name), name


def test_taems_io_exports() -> None:
    assert sorted(taems.io.__all__) == [
        "Parsed",
        "SourceMap",
        "dumps",
        "dumps_json",
        "dumps_toml",
        "load",
        "load_any",
        "loads",
        "loads_json",
        "loads_toml",
        "parse",
    ]


def test_taems_update_exports() -> None:
    assert sorted(taems.update.__all__) == [
        "LiveStructure",
        "add_commitment",
        "add_interrelationship",
        "add_node",
        "empirical",
        "learn_outcome",
        "update_outcome",
    ]


def test_distribution_doctests_pass() -> None:
    import doctest

    import taems.distribution

    failures, tried = doctest.testmod(taems.distribution)
    assert tried > 0 and failures == 0


def test_taems_dot_and_graphviz_exports() -> None:
    import taems.dot
    import taems.io.graphviz

    assert taems.dot.__all__ == ["to_dot"]
    assert sorted(taems.io.graphviz.__all__) == ["Rendered", "render"]
