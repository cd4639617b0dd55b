"""The lifecycle states of an agent (FIPA agent management, as JADE names them)."""

from __future__ import annotations

from enum import Enum
from typing import final

__all__ = ["AgentState"]


@final
class AgentState(Enum):
    """Where an agent is in its life.

    Transitions: ``INITIATED`` (constructed, not started) -> ``ACTIVE`` (its
    behaviours run) <-> ``SUSPENDED`` (none run, messages are kept);
    ``WAITING`` is ``ACTIVE`` with every live behaviour blocked in ``receive``
    or a clock sleep; any state -> ``DELETED`` (final). The white pages record
    ``ACTIVE`` and ``SUSPENDED`` (``WAITING`` changes too often to publish).
    """

    INITIATED = "initiated"
    ACTIVE = "active"
    SUSPENDED = "suspended"
    WAITING = "waiting"
    DELETED = "deleted"
