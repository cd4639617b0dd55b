"""The paper's two-agent demo: a CFP, a proposal, an acceptance, and a meeting.

``commAgent`` sends ``recAgent`` a CFP with candidate coordinates; ``recAgent``
picks the one nearest to itself (Euclidean distance) and PROPOSEs it;
``commAgent`` sends ACCEPT-PROPOSAL and starts moving there; on the acceptance
``recAgent`` moves there too. A static marker stands at the destination, and
``recAgent``'s sensor detects it without colliding.

Across processes (each agent and the world in its own)::

    agentrt boot --agents scenarios/commrec.toml

In one process, on a virtual clock (what CI runs)::

    python scenarios/commrec.py
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.acl.template import MessageTemplate
from agentrt.behaviours.simple import OneShotBehaviour
from world.embodied import EmbodiedAgent

__all__ = ["CommAgent", "DemoConfig", "RecAgent", "main", "nearest"]

CONVERSATION = "commrec-meeting-point"
HERE = Path(__file__).resolve().parent


def nearest(position: tuple[float, float], candidates: Sequence[Sequence[float]]) -> list[float]:
    """The candidate with the smallest Euclidean distance to ``position`` (first on ties).

    >>> nearest((0.0, 0.0), [[3, 4], [1, 1], [1, -1]])
    [1.0, 1.0]
    """
    best = min(candidates, key=lambda c: math.hypot(c[0] - position[0], c[1] - position[1]))
    return [float(best[0]), float(best[1])]


class CommAgent(EmbodiedAgent):
    """Proposes meeting points to ``partner`` and goes where they agree to meet."""

    def __init__(
        self,
        name: str,
        *,
        partner: str = "recAgent",
        candidates: Sequence[Sequence[float]] = ((120, 340), (520, 260), (300, 60)),
    ) -> None:
        super().__init__(name)
        self.partner = partner
        self.candidates = [[float(x), float(y)] for x, y in candidates]

    async def setup(self) -> None:
        """Start the body, then the negotiation."""
        await super().setup()
        self.add_behaviour(_Propose(self), MessageTemplate(conversation_id=CONVERSATION))


class RecAgent(EmbodiedAgent):
    """Answers a CFP with the nearest candidate and goes there once accepted."""

    async def setup(self) -> None:
        """Start the body, the answer to the CFP, and the sensor watch."""
        await super().setup()
        self.add_behaviour(_Answer(self), MessageTemplate(conversation_id=CONVERSATION))
        self.add_behaviour(_WatchSensor(self))


class _Propose(OneShotBehaviour):
    def __init__(self, owner: CommAgent) -> None:
        super().__init__(name="propose-meeting")
        self._owner = owner

    async def run(self) -> None:
        owner = self._owner
        partner = AID(owner.partner)
        await owner.ams.wait_joined(owner.partner)
        await owner.body.wait_for(lambda p: True)  # the world knows us
        await self.send(
            ACLMessage(
                Performative.CFP,
                receivers=(partner,),
                content=json.dumps(owner.candidates),
                language="json",
                conversation_id=CONVERSATION,
                reply_with="cfp-1",
            )
        )
        proposal = await self.receive()
        assert proposal is not None
        if proposal.performative is not Performative.PROPOSE:
            owner.log.warning("no proposal", got=proposal.performative.value)
            return
        point = json.loads(str(proposal.content))
        await self.send(proposal.create_reply(Performative.ACCEPT_PROPOSAL, json.dumps(point)))
        owner.log.info("accepted meeting point", point=point)
        owner.body.move_to((point[0], point[1]))


class _Answer(OneShotBehaviour):
    def __init__(self, owner: RecAgent) -> None:
        super().__init__(name="answer-cfp")
        self._owner = owner

    async def run(self) -> None:
        owner = self._owner
        cfp = await self.receive()
        assert cfp is not None
        if cfp.performative is not Performative.CFP:
            return
        here = (await owner.body.wait_for(lambda p: True)).position
        point = nearest(here, json.loads(str(cfp.content)))
        await self.send(
            cfp.create_reply(Performative.PROPOSE, json.dumps(point), reply_with="propose-1")
        )
        answer = await self.receive()
        assert answer is not None
        if answer.performative is Performative.ACCEPT_PROPOSAL:
            owner.log.info("proposal accepted; moving", point=point)
            owner.body.move_to((point[0], point[1]))


class _WatchSensor(OneShotBehaviour):
    def __init__(self, owner: RecAgent) -> None:
        super().__init__(name="watch-sensor")
        self._owner = owner

    async def run(self) -> None:
        event = await self._owner.body.wait_event(lambda e: e.startswith("sensor_begin"))
        self._owner.log.info("sensor detected an object without colliding", contact=event)


DEFAULT_SCENARIO = HERE / "commrec.world.toml"


@dataclass(frozen=True)
class DemoConfig:
    """A single-process run of the demo.

    Attributes:
        scenario: The world scenario file.
        render: Write an animated GIF of the run here (None: do not render).
    """

    scenario: Path = DEFAULT_SCENARIO
    render: Path | None = None


async def run(config: DemoConfig) -> bool:
    """Run the demo in one container on a virtual clock; True when both arrived."""
    from agentrt.clock import VirtualClock
    from agentrt.container import Container
    from world.local import LocalWorld
    from world.scenario import load_scenario
    from world.server import RunOptions

    scenario = load_scenario(config.scenario)
    world = LocalWorld(
        scenario,
        scenario_text=config.scenario.read_text(encoding="utf-8"),
        options=RunOptions(render=config.render),
    )
    async with Container(platform="commrec", clock=VirtualClock(autojump=True)) as container:
        await container.start(CommAgent("commAgent"))
        await container.start(RecAgent("recAgent"))
        await container.start(world)
        summary = await world.wait_summary()
    for line in summary.lines():
        print(line)
    return summary.goal_met


def main(config: DemoConfig) -> int:
    """Run the demo in one process; exit code 0 when both agents met."""
    import asyncio

    return 0 if asyncio.run(run(config)) else 1


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--render", type=Path, default=None, metavar="OUT.gif")
    args = parser.parse_args()
    raise SystemExit(main(DemoConfig(args.scenario, args.render)))
