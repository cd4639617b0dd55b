"""Errors raised by agents, behaviours and containers.

The tree (transport and ACL errors live in their packages and are re-exported
by :mod:`agentrt`)::

    Exception
    ├── RuntimeError
    │   └── AgentStateError      the operation is not allowed in the agent's state
    ├── AgentSetupError          an agent's setup() raised; start() gives up
    └── ValueError
        └── FSMError             an FSM is ill-formed, or has no transition to take
"""

from __future__ import annotations

from typing import final

__all__ = ["AgentSetupError", "AgentStateError", "FSMError"]


@final
class AgentStateError(RuntimeError):
    """An agent operation that its lifecycle state does not allow
    (starting an agent twice, sending before it is started, ...)."""


@final
class AgentSetupError(Exception):
    """``Agent.setup`` raised, so the agent was not started.

    The original exception is the ``__cause__``; the agent is ``DELETED`` and
    its name is free again.
    """


@final
class FSMError(ValueError):
    """An :class:`~agentrt.behaviours.FSMBehaviour` cannot run.

    Raised when the FSM starts and its states or transitions are invalid (the
    message names the state or transition), or when a state ends with an exit
    code that no transition covers.
    """
