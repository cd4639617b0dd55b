"""TAEMS: task structures, their textual format and their semantics.

The model (:mod:`taems.model`) is immutable; :func:`loads`/:func:`load` read the
TTAEMS text format, :func:`dumps` writes it; :func:`validate` lists structural
problems; :func:`evaluate` computes what a schedule achieves and is the single
source of truth for quality, cost and duration.
"""

from taems._exceptions import (
    DistributionError,
    EvaluationError,
    Location,
    ParseError,
    StructureError,
    StructureIssue,
    TaemsError,
)
from taems.distribution import MAX_SUPPORT, PROBABILITY_TOLERANCE, Distribution
from taems.evaluation import Evaluation, MethodResult, Observed, evaluate
from taems.io import dumps, load, loads, parse
from taems.model import (
    Agent,
    Attributes,
    Commitment,
    CommitmentType,
    EvaluationCriteria,
    Interrelationship,
    Method,
    NleKind,
    Node,
    Outcome,
    Qaf,
    Resource,
    ResourceModel,
    ScheduleElement,
    ScheduleSpec,
    Structure,
    StructureIndex,
    Task,
)
from taems.validation import validate

__all__ = [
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
