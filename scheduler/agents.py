"""A ready agent that plans with TAEMS and coordinates with the collaboration toolkit.

:class:`CoordinatingAgent` is the paper's police agent: it loads its TAEMS
structure, plans with its criteria, offers help (a ``taems-coordination``
service in the yellow pages) and, as a requester, asks the helpers it needs once
they are in the yellow pages. It reports what it agreed and its plan to an agent
named in its arguments, so a test or a supervisor can watch two processes reach
the same commitment. Start one with ``agentrt agent --class
scheduler.agents:CoordinatingAgent --name Police-A --args '{...}'``.

Arguments (``--args`` JSON):

* ``file`` (string, required): the TAEMS file (``.ttaems``, ``.toml`` or ``.json``).
* ``criteria`` (string): as for ``agentrt taems schedule`` (default ``quality=1``).
* ``request`` (bool): whether to ask for help (default ``false``: only help).
* ``timeout`` (number): seconds a helper has to answer (default 30).
* ``report_to`` (string): ``name@platform`` to send reports to (INFORM, JSON).

A report is a JSON object: ``agent``, ``plan`` (``[method, start, finish]``
triples), ``quality``, ``cost``, ``finish_time``, ``commitments`` (``[task, est,
deadline]`` triples) and ``verdicts`` (the requester's, one per request).
"""

from __future__ import annotations

import json
from pathlib import Path

import taems
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.agent import Agent
from agentrt.transport import Service
from scheduler.behaviours import HelpRequester, HelpResponder, Planner
from scheduler.criteria import Criteria

__all__ = ["SERVICE", "AgentArgumentError", "CoordinatingAgent", "report"]

SERVICE = "taems-coordination"
"""The yellow-pages service type a helper registers."""


class AgentArgumentError(ValueError):
    """A start-up argument that is missing or of the wrong type."""


def report(planner: Planner, verdicts: tuple[str, ...] = ()) -> str:
    """The JSON report of ``planner``'s plan and commitments."""
    plan = planner.plan
    return json.dumps(
        {
            "agent": planner.agent,
            "plan": [list(e) for e in plan.elements] if plan is not None else [],
            "quality": plan.quality if plan is not None else 0.0,
            "cost": plan.cost if plan is not None else 0.0,
            "finish_time": plan.finish_time if plan is not None else 0.0,
            "commitments": [
                [c.task, c.earliest_start_time or 0.0, c.deadline] for c in planner.commitments
            ],
            "verdicts": list(verdicts),
        }
    )


class CoordinatingAgent(Agent):
    """Plans its TAEMS structure; helps others, and asks for help when ``request`` is set."""

    async def setup(self) -> None:
        """Load the structure, plan, register the service, start the behaviours."""
        path = Path(self._text("file", None))
        criteria = Criteria.parse(self._text("criteria", "quality=1"))
        structure = taems.load(path)
        self.planner = Planner(structure, criteria, agent=self.name)
        await self.planner.replan()
        _ReportingResponder(self.planner).start(self)
        await self.df.register(Service(SERVICE, self.name))
        if self._flag("request"):
            self.add_behaviour(_Requester(self.planner, timeout=self._number("timeout", 30.0)))

    async def send_report(self, verdicts: tuple[str, ...] = ()) -> None:
        """Send :func:`report` to ``report_to``, if one was given."""
        target = self.arguments.get("report_to")
        if not isinstance(target, str):
            return
        await self.send(
            ACLMessage(
                Performative.INFORM,
                receivers=(AID.parse(target),),
                content=report(self.planner, verdicts),
                language="json",
            )
        )

    def _text(self, name: str, default: str | None) -> str:
        value = self.arguments.get(name, default)
        if not isinstance(value, str):
            raise AgentArgumentError(f"argument {name!r}: expected a string, got {value!r}")
        return value

    def _number(self, name: str, default: float) -> float:
        value = self.arguments.get(name, default)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise AgentArgumentError(f"argument {name!r}: expected a number, got {value!r}")
        return float(value)

    def _flag(self, name: str) -> bool:
        value = self.arguments.get(name, False)
        if not isinstance(value, bool):
            raise AgentArgumentError(f"argument {name!r}: expected true or false, got {value!r}")
        return value


class _ReportingResponder(HelpResponder):
    async def handle_accept(self, accept: ACLMessage, proposal: ACLMessage) -> ACLMessage:
        answer = await super().handle_accept(accept, proposal)
        if answer.performative is Performative.INFORM:
            assert isinstance(self.agent, CoordinatingAgent)
            await self.agent.send_report()
        return answer


class _Requester(HelpRequester):
    async def ready(self, helper: str) -> None:
        """Wait (by DF events, not by time) until ``helper`` offers coordination."""
        # Subscribe before searching, so a registration in between is not missed.
        async with await self.agent.df.subscribe(SERVICE) as new:
            if any(e.aid.name == helper for e in await self.agent.df.search(SERVICE)):
                return
            async for entry in new:
                if entry.aid.name == helper:
                    return

    async def run(self) -> None:
        await super().run()
        assert isinstance(self.agent, CoordinatingAgent)
        verdicts = tuple(e.verdict.name.lower() if e.verdict else "none" for e in self.exchanges)
        await self.agent.send_report(verdicts)
