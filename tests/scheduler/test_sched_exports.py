"""The scheduler's public surface is pinned: adding or dropping a name is a decision."""

import scheduler
import scheduler.agents
import scheduler.behaviours


def test_scheduler_exports() -> None:
    assert sorted(scheduler.__all__) == sorted(
        [
            "DEFAULT_FOCUS",
            "UNACCEPTABLE",
            "Clock",
            "CollaborationError",
            "CoordinationRequest",
            "Criteria",
            "CriteriaError",
            "Decision",
            "Element",
            "Gain",
            "Metrics",
            "Rateable",
            "Schedule",
            "ScheduleResult",
            "ScheduleStatus",
            "TooLargeError",
            "Verdict",
            "acceptable",
            "adopt",
            "coordination_requests",
            "evaluate_request",
            "exhaustive_schedule",
            "quality_gain",
            "rate",
            "reconsider",
            "schedule",
            "sequence_count",
        ]
    )
    for name in scheduler.__all__:
        assert hasattr(scheduler, name), name


def test_behaviour_and_agent_modules_export_what_they_document() -> None:
    assert sorted(scheduler.behaviours.__all__) == sorted(
        [
            "ONTOLOGY",
            "ContentError",
            "Exchange",
            "HelpRequester",
            "HelpResponder",
            "Planner",
            "RunIn",
            "decode_request",
            "encode_request",
            "inline",
        ]
    )
    assert sorted(scheduler.agents.__all__) == sorted(
        [
            "AgentArgumentError",
            "CoordinatingAgent",
            "SERVICE",
            "report",
        ]
    )
