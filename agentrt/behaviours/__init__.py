"""Behaviours: the units of work an agent schedules on its event loop.

Pick the cadence by the class and put the work in its hook: ``run`` for
:class:`OneShotBehaviour` and :class:`CyclicBehaviour`, ``on_tick`` for
:class:`TickerBehaviour`, ``on_wake`` for :class:`WakerBehaviour`. Compose with
:class:`FSMBehaviour`, :class:`SequentialBehaviour` and :class:`ParallelBehaviour`.
"""

from agentrt.behaviours.base import Behaviour, FailurePolicy
from agentrt.behaviours.composite import (
    WHEN_ALL,
    WHEN_ANY,
    ParallelBehaviour,
    SequentialBehaviour,
    When,
)
from agentrt.behaviours.fsm import FSMBehaviour
from agentrt.behaviours.simple import CyclicBehaviour, OneShotBehaviour
from agentrt.behaviours.timed import TickerBehaviour, WakerBehaviour

__all__ = [
    "WHEN_ALL",
    "WHEN_ANY",
    "Behaviour",
    "CyclicBehaviour",
    "FSMBehaviour",
    "FailurePolicy",
    "OneShotBehaviour",
    "ParallelBehaviour",
    "SequentialBehaviour",
    "TickerBehaviour",
    "WakerBehaviour",
    "When",
]
