"""The 22 FIPA communicative acts (FIPA SC00037J)."""

from __future__ import annotations

from enum import StrEnum
from typing import final

__all__ = ["Performative"]


@final
class Performative(StrEnum):
    """A FIPA performative: what the sender means by a message.

    The value is the FIPA name (``"accept-proposal"``), which is also what both
    codecs put on the wire, so ``Performative("cfp") is Performative.CFP``.

    >>> Performative("query-if")
    <Performative.QUERY_IF: 'query-if'>
    >>> len(Performative)
    22
    """

    ACCEPT_PROPOSAL = "accept-proposal"
    AGREE = "agree"
    CANCEL = "cancel"
    CFP = "cfp"
    CONFIRM = "confirm"
    DISCONFIRM = "disconfirm"
    FAILURE = "failure"
    INFORM = "inform"
    INFORM_IF = "inform-if"
    INFORM_REF = "inform-ref"
    NOT_UNDERSTOOD = "not-understood"
    PROPAGATE = "propagate"
    PROPOSE = "propose"
    PROXY = "proxy"
    QUERY_IF = "query-if"
    QUERY_REF = "query-ref"
    REFUSE = "refuse"
    REJECT_PROPOSAL = "reject-proposal"
    REQUEST = "request"
    REQUEST_WHEN = "request-when"
    REQUEST_WHENEVER = "request-whenever"
    SUBSCRIBE = "subscribe"
