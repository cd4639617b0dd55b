"""Design-to-Criteria scheduling and the collaboration toolkit over TAEMS.

:func:`schedule` is the heuristic Design-to-Criteria scheduler and
:func:`exhaustive_schedule` its exhaustive reference; both rank schedules with
:func:`rate` by :class:`Criteria`. The collaboration toolkit decides when to ask
another agent for help (:func:`coordination_requests`) and whether to grant a
request (:func:`evaluate_request`, :func:`reconsider`).
"""

from scheduler.collaboration import (
    CollaborationError,
    CoordinationRequest,
    Decision,
    Gain,
    Verdict,
    adopt,
    coordination_requests,
    evaluate_request,
    quality_gain,
    reconsider,
)
from scheduler.criteria import Criteria, CriteriaError
from scheduler.dtc import DEFAULT_FOCUS, Clock, schedule
from scheduler.exhaustive import TooLargeError, exhaustive_schedule, sequence_count
from scheduler.rating import UNACCEPTABLE, Metrics, Rateable, acceptable, rate
from scheduler.result import Element, Schedule, ScheduleResult, ScheduleStatus

__all__ = [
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
