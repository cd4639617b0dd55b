"""Agents the integration tests run in separate OS processes.

Copied next to each test's boot file (whose folder is on ``sys.path``), or found
through ``--path`` by ``agentrt agent``. Each agent reports what the test needs
by messages, never by files or timing.
"""

from __future__ import annotations

import os
from pathlib import Path

from agentrt import ACLMessage, Agent, CyclicBehaviour, OneShotBehaviour, Performative, Service
from agentrt.acl import AID


class Echo(CyclicBehaviour):
    """Answers every request with an INFORM carrying ``greeting + content``."""

    async def run(self) -> None:
        msg = await self.receive()
        if msg is None or msg.performative is not Performative.REQUEST:
            return
        greeting = str(self.agent.arguments.get("greeting", ""))
        content = msg.content if isinstance(msg.content, str) else ""
        await self.send(msg.create_reply(Performative.INFORM, greeting + content))


class EchoAgent(Agent):
    """Echoes requests; registers an ``echo`` service in the DF when ``service`` is given."""

    async def setup(self) -> None:
        service = self.arguments.get("service")
        if isinstance(service, str):
            await self.df.register(Service("echo", service, {"owner": self.name}))
        self.add_behaviour(Echo())


class Bid(CyclicBehaviour):
    """Contract Net participant: proposes its price for a CFP, performs when accepted."""

    async def run(self) -> None:
        msg = await self.receive()
        if msg is None:
            return
        if msg.performative is Performative.CFP:
            price = str(self.agent.arguments["price"])
            await self.send(msg.create_reply(Performative.PROPOSE, price))
        elif msg.performative is Performative.ACCEPT_PROPOSAL:
            await self.send(msg.create_reply(Performative.INFORM, f"done by {self.agent.name}"))


class BidderAgent(Agent):
    """Offers a ``transport`` service and bids ``price`` on calls for proposals."""

    async def setup(self) -> None:
        await self.df.register(Service("transport", self.name))
        self.add_behaviour(Bid())


class Contract(OneShotBehaviour):
    """Contract Net initiator: CFP to every ``transport`` provider, accept the cheapest.

    Waits (event-driven, through the DF subscription) until ``expect`` providers
    are registered, then reports ``winner=<name> <inform content>`` to ``report_to``.
    """

    async def run(self) -> None:
        agent = self.agent
        expect = int(str(agent.arguments["expect"]))
        providers = await agent.df.search("transport")
        if len(providers) < expect:
            async with await agent.df.subscribe("transport") as new:
                async for _ in new:
                    providers = await agent.df.search("transport")
                    if len(providers) >= expect:
                        break
        bidders = tuple(entry.aid for entry in providers)
        await self.send(
            ACLMessage(
                Performative.CFP,
                receivers=bidders,
                content="move crate",
                conversation_id="cn-1",
                reply_with="cfp-1",
                protocol="fipa-contract-net",
            )
        )
        proposals: list[ACLMessage] = []
        while len(proposals) < len(bidders):
            msg = await self.receive()
            if msg is not None and msg.performative is Performative.PROPOSE:
                proposals.append(msg)
        best = min(proposals, key=lambda m: float(str(m.content)))
        for proposal in proposals:
            verdict = (
                Performative.ACCEPT_PROPOSAL if proposal is best else Performative.REJECT_PROPOSAL
            )
            await self.send(proposal.create_reply(verdict, reply_with=f"v-{proposal.sender}"))
        done = await self.receive()
        assert done is not None and best.sender is not None
        report = AID.parse(str(agent.arguments["report_to"]))
        await self.send(
            ACLMessage(
                Performative.INFORM,
                receivers=(report,),
                content=f"winner={best.sender.name} {done.content!s}",
            )
        )


class InitiatorAgent(Agent):
    """Runs one Contract Net round (see :class:`Contract`)."""

    async def setup(self) -> None:
        self.add_behaviour(Contract())


class FlakyAgent(EchoAgent):
    """Fails its first construction (creating ``marker``), echoes from the second on.

    Failing before the container starts it means the first process never
    appears in the AMS, so the boot's restart is the only way it becomes live.
    """

    def __init__(self, name: str, *, marker: str) -> None:
        path = Path(marker)
        if not path.exists():
            path.write_text("failed once")
            raise RuntimeError("flaky agent fails its first start")
        super().__init__(name, marker=marker)


class WorldStandIn(Agent):
    """Stands in for ``agentrt world`` in supervisor tests: ends the run with ``code``.

    It waits (through AMS events) until ``agent`` is live, then stops its
    process with exit code ``code``, as a world does when its scenario's goal is met.
    """

    async def setup(self) -> None:
        self.add_behaviour(_EndWhenLive())


class _EndWhenLive(OneShotBehaviour):
    async def run(self) -> None:
        wanted = str(self.agent.arguments["agent"])
        async with await self.agent.ams.subscribe() as events:
            if not any(e.aid.name == wanted for e in await self.agent.ams.search()):
                async for event in events:
                    if event.entry.aid.name == wanted:
                        break
        os._exit(int(str(self.agent.arguments["code"])))
