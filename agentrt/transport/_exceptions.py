"""Errors raised by transports, the white and yellow pages and subscriptions.

The tree::

    Exception
    ├── ValueError
    │   └── AgentNameInUseError   a live agent already has that name
    └── RuntimeError
        ├── TransportClosedError  the transport was closed (by its owner)
        ├── ClosedResourceError   you closed this subscription and then used it
        └── EndOfStream           the other side closed it: no more items will come
"""

from __future__ import annotations

from typing import final

__all__ = ["AgentNameInUseError", "ClosedResourceError", "EndOfStream", "TransportClosedError"]


@final
class AgentNameInUseError(ValueError):
    """Registering an agent whose AID is already live on the platform.

    Attributes:
        aid: the AID that is taken (an :class:`agentrt.acl.AID`).
        holder: the container that holds it, when known.
    """

    def __init__(self, aid: object, holder: str | None = None) -> None:
        self.aid = aid
        self.holder = holder
        where = f" (in container {holder!r})" if holder else ""
        super().__init__(f"agent name {aid} is already in use by a live agent{where}")


@final
class TransportClosedError(RuntimeError):
    """An operation on a transport after :meth:`~agentrt.transport.Transport.aclose`."""


@final
class ClosedResourceError(RuntimeError):
    """A subscription was used after this side closed it."""


@final
class EndOfStream(RuntimeError):
    """The providing side ended a subscription: nothing more will arrive."""
