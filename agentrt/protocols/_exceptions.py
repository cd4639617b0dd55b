"""Errors of the interaction protocols.

The tree::

    Exception
    └── ProtocolError               a protocol behaviour cannot do what was asked
        └── ConversationFailedError an initiator ended without a result
"""

from __future__ import annotations

from typing import final

__all__ = ["ConversationFailedError", "ProtocolError"]


class ProtocolError(Exception):
    """A protocol behaviour was misused or misconfigured.

    Raised for a behaviour added without its routing template, a hook that
    returns a reply of the wrong kind (responders log it and answer
    ``FAILURE`` instead), or an initiator with no deadline.
    """


@final
class ConversationFailedError(ProtocolError):
    """:meth:`Initiator.result` has no result to give.

    The initiator's code (a hook) raised, it was killed, or its agent was
    deleted before the conversation ended. A raised hook's exception is the
    ``__cause__``.
    """
