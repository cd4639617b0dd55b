"""Mapping between a container clock and the absolute instants of ``reply_by``."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from typing import final

from agentrt.clock import Clock

__all__ = ["TimeBase"]


@final
@dataclass(frozen=True, slots=True)
class TimeBase:
    """One instant seen on both time lines: ``clock`` seconds is ``wall``.

    ACL's ``reply_by`` is an absolute, timezone-aware instant, while agents
    measure time on their container's :class:`~agentrt.Clock` (float seconds
    on the clock's own line, possibly virtual). An initiator converts its
    deadline to ``reply_by`` and back through a time base, so the deadline it
    enforces is always on its own clock and the one it writes on the wire
    names the same moment. Conversion is exact up to float rounding.

    >>> base = TimeBase(datetime(2026, 1, 1, tzinfo=UTC), 100.0)
    >>> base.to_datetime(102.5).isoformat()
    '2026-01-01T00:00:02.500000+00:00'
    >>> base.to_clock(datetime(2026, 1, 1, 0, 0, 10, tzinfo=UTC))
    110.0
    """

    wall: datetime
    clock: float

    def __post_init__(self) -> None:
        if self.wall.utcoffset() is None:
            raise ValueError(
                f"TimeBase.wall: expected a timezone-aware datetime, got {self.wall!r}"
            )

    @classmethod
    def sample(cls, clock: Clock) -> TimeBase:
        """Pair ``clock.now()`` with the current UTC wall-clock time.

        This is what an initiator uses when given no time base: the one place
        the protocols read the wall clock, and only to write ``reply_by``.
        """
        return cls(datetime.now(UTC), clock.now())

    def to_datetime(self, t: float) -> datetime:
        """The UTC instant of clock time ``t``."""
        return self.wall + timedelta(seconds=t - self.clock)

    def to_clock(self, instant: datetime) -> float:
        """The clock time of ``instant`` (timezone-aware)."""
        return self.clock + (instant - self.wall).total_seconds()
