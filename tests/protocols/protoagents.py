"""Responder agents the zenoh tests run in separate OS processes (``agentrt agent``).

Copied next to each test's working folder and loaded by ``--class
protoagents:NAME``; each reports only through the protocol it runs.
"""

from __future__ import annotations

from agentrt import ACLMessage, Agent, Performative, TickerBehaviour
from agentrt.protocols import (
    ContractNetResponder,
    ProposeResponder,
    QueryResponder,
    RequestResponder,
    SubscriptionResponder,
)

P = Performative


async def agree(request: ACLMessage) -> ACLMessage:
    return request.create_reply(P.AGREE)


async def done(request: ACLMessage) -> ACLMessage:
    return request.create_reply(P.INFORM, f"done {request.content!s}")


async def battery(query: ACLMessage) -> ACLMessage:
    return query.create_reply(P.INFORM_REF, "0.8")


async def near_only(proposal: ACLMessage) -> ACLMessage:
    ok = "near" in str(proposal.content)
    return proposal.create_reply(P.ACCEPT_PROPOSAL if ok else P.REJECT_PROPOSAL)


class SilentAgent(Agent):
    """Never answers anything (its messages stay unread)."""


class RequestAgent(Agent):
    """Agrees to every request, then informs ``done <content>``."""

    async def setup(self) -> None:
        RequestResponder(on_request=agree, on_result=done).start(self)


class QueryAgent(Agent):
    """Answers every query-ref with its battery level."""

    async def setup(self) -> None:
        QueryResponder(on_result=battery).start(self)


class ProposeAgent(Agent):
    """Accepts proposals that say ``near``, rejects the rest."""

    async def setup(self) -> None:
        ProposeResponder(on_proposal=near_only).start(self)


class BidderAgent(Agent):
    """Bids its ``price`` argument on every CFP; informs ``done by <name>`` when accepted."""

    async def setup(self) -> None:
        price = str(self.arguments["price"])

        async def bid(cfp: ACLMessage) -> ACLMessage:
            return cfp.create_reply(P.PROPOSE, price)

        async def work(accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
            return accept.create_reply(P.INFORM, f"done by {self.name}")

        ContractNetResponder(on_cfp=bid, on_accept=work).start(self)


class Tick(TickerBehaviour):
    """Tells every subscriber the tick count, each period."""

    def __init__(self, publisher: SubscriptionResponder) -> None:
        super().__init__(period=0.05)
        self.publisher = publisher
        self.count = 0

    async def on_tick(self) -> None:
        self.count += 1
        await self.publisher.notify(f"tick {self.count}")


class PublisherAgent(Agent):
    """Accepts subscriptions and informs subscribers of a tick count."""

    async def setup(self) -> None:
        publisher = SubscriptionResponder().start(self)
        self.add_behaviour(Tick(publisher))
