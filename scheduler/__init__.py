"""Design-to-Criteria scheduling and the collaboration toolkit over TAEMS."""

from scheduler.criteria import Criteria, CriteriaError
from scheduler.rating import UNACCEPTABLE, Metrics, Rateable, acceptable, rate

__all__ = [
    "UNACCEPTABLE",
    "Criteria",
    "CriteriaError",
    "Metrics",
    "Rateable",
    "acceptable",
    "rate",
]
