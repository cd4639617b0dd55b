"""A buyer negotiates with sellers found in the yellow pages (FIPA Contract Net, by hand).

The buyer looks up every agent offering ``book-selling`` in the DF, sends each
a CFP for the item, collects their PROPOSE (or REFUSE) replies until all have
answered or the deadline passes, accepts the cheapest proposal, rejects the
others, and waits for the winner's INFORM. Every message is printed as it is
sent. All agents then delete themselves and the program ends.

Run: ``python -m scenarios.negotiation [--item TITLE]``.
"""

from __future__ import annotations

import argparse
import asyncio
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta

from agentrt import (
    AID,
    ACLMessage,
    Agent,
    Container,
    CyclicBehaviour,
    MessageTemplate,
    OneShotBehaviour,
    Performative,
    Service,
)

__all__ = ["NegotiationConfig", "Outcome", "main"]

PROTOCOL = "fipa-contract-net"


def _default_sellers() -> dict[str, int | None]:
    return {"seller-a": 42, "seller-b": 35, "seller-c": 38}


@dataclass(frozen=True)
class NegotiationConfig:
    """What is negotiated.

    Attributes:
        item: the title the buyer wants.
        sellers: each seller's price in euros, or ``None`` for a seller that refuses.
        deadline: seconds the buyer waits for proposals.
    """

    item: str = "The Art of Agent-Oriented Modeling"
    sellers: Mapping[str, int | None] = field(default_factory=_default_sellers)
    deadline: float = 2.0


@dataclass(frozen=True)
class Outcome:
    """How it ended: the winner and price (``None`` when nobody proposed) and the transcript."""

    winner: str | None
    price: int | None
    transcript: tuple[str, ...]


def _describe(msg: ACLMessage) -> str:
    to = ", ".join(r.name for r in msg.receivers)
    sender = msg.sender.name if msg.sender is not None else "?"
    return f"{sender} -> {to}: {msg.performative.value} {msg.content!s}"


class _Transcript:
    """Prints each line and keeps it for the outcome."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def say(self, line: str) -> None:
        self.lines.append(line)
        print(line, flush=True)


class _Sell(CyclicBehaviour):
    """Answers CFPs with the seller's price; confirms an accepted proposal."""

    def __init__(self, price: int | None, transcript: _Transcript) -> None:
        super().__init__()
        self.price = price
        self.transcript = transcript

    async def run(self) -> None:
        msg = await self.receive()
        assert msg is not None
        me = self.agent.aid
        if msg.performative is Performative.CFP:
            if self.price is None:
                reply = msg.create_reply(Performative.REFUSE, content="out of stock", sender=me)
            else:
                reply = msg.create_reply(Performative.PROPOSE, content=str(self.price), sender=me)
            self.transcript.say(_describe(reply))
            await self.send(reply)
        elif msg.performative is Performative.ACCEPT_PROPOSAL:
            sold = f"sold at {self.price}"
            reply = msg.create_reply(Performative.INFORM, content=sold, sender=me)
            self.transcript.say(_describe(reply))
            await self.send(reply)
            await self.agent.delete()
        elif msg.performative is Performative.REJECT_PROPOSAL:
            await self.agent.delete()


class Seller(Agent):
    """Registers ``book-selling`` in the DF and sells at a fixed price."""

    def __init__(self, name: str, price: int | None, transcript: _Transcript) -> None:
        super().__init__(name)
        self.price = price
        self.transcript = transcript

    async def setup(self) -> None:
        await self.df.register(Service(type="book-selling", name=f"{self.name}-books"))
        self.add_behaviour(_Sell(self.price, self.transcript), MessageTemplate(protocol=PROTOCOL))


class _Buy(OneShotBehaviour):
    """One round of Contract Net from the initiator's side."""

    def __init__(self, config: NegotiationConfig, transcript: _Transcript) -> None:
        super().__init__()
        self.config = config
        self.transcript = transcript
        self.winner: str | None = None
        self.price: int | None = None

    async def run(self) -> None:
        sellers = [entry.aid for entry in await self.agent.df.search(type="book-selling")]
        self.transcript.say(f"buyer found {len(sellers)} sellers: {[s.name for s in sellers]}")
        conversation = "buy-1"
        cfp = ACLMessage(
            Performative.CFP,
            sender=self.agent.aid,
            receivers=tuple(sellers),
            content=self.config.item,
            protocol=PROTOCOL,
            conversation_id=conversation,
            reply_with="cfp-1",
            reply_by=datetime.now(UTC) + timedelta(seconds=self.config.deadline),
        )
        self.transcript.say(_describe(cfp))
        await self.send(cfp)
        proposals: dict[AID, int] = {}
        answered: set[AID] = set()
        deadline = self.clock.now() + self.config.deadline
        while len(answered) < len(sellers):
            reply = await self.receive(timeout=max(0.0, deadline - self.clock.now()))
            if reply is None:
                self.transcript.say("buyer: deadline passed")
                break
            if reply.sender is None or reply.conversation_id != conversation:
                continue
            answered.add(reply.sender)
            if reply.performative is Performative.PROPOSE and isinstance(reply.content, str):
                proposals[reply.sender] = int(reply.content)
        for seller in sellers:
            if seller not in answered:
                self.transcript.say(f"buyer: no answer from {seller.name}")
        if not proposals:
            self.transcript.say("buyer: nobody proposed")
            await self.agent.delete()
            return
        best = min(proposals, key=lambda s: (proposals[s], str(s)))
        for seller in proposals:
            accepted = seller == best
            decision = ACLMessage(
                Performative.ACCEPT_PROPOSAL if accepted else Performative.REJECT_PROPOSAL,
                receivers=(seller,),
                content=f"{self.config.item} at {proposals[seller]}",
                protocol=PROTOCOL,
                conversation_id=conversation,
                sender=self.agent.aid,
            )
            self.transcript.say(_describe(decision))
            await self.send(decision)
        done = await self.receive(timeout=self.config.deadline)
        if done is not None and done.performative is Performative.INFORM:
            self.winner, self.price = best.name, proposals[best]
            item = self.config.item
            self.transcript.say(f"buyer bought {item!r} from {best.name} for {self.price}")
        await self.agent.delete()


async def run(config: NegotiationConfig) -> Outcome:
    """Run the negotiation in one container until every agent has deleted itself."""
    transcript = _Transcript()
    buy = _Buy(config, transcript)
    async with Container(platform="market") as container:
        for name, price in config.sellers.items():
            await container.start(Seller(name, price, transcript))
        buyer = Agent("buyer")
        buyer.add_behaviour(buy, MessageTemplate(conversation_id="buy-1"))
        await container.start(buyer)
        await buyer.wait_deleted()
        # Sellers that never heard back (refusers) have nothing more to wait for.
        for agent in list(container.agents.values()):
            await agent.delete()
        await container.wait()
    return Outcome(buy.winner, buy.price, tuple(transcript.lines))


def main(config: NegotiationConfig) -> Outcome:
    """Run the scenario with ``config`` and return how it ended."""
    return asyncio.run(run(config))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="A buyer negotiates with sellers (Contract Net).")
    parser.add_argument("--item", default=NegotiationConfig.item, help="the title to buy")
    outcome = main(NegotiationConfig(item=parser.parse_args().item))
    raise SystemExit(0 if outcome.winner is not None else 1)
