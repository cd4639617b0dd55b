"""Embodied test agents for the comm-range test across processes.

``Walker`` says "far" to ``Listener`` while out of radio range, then drives into
range and says "near". ``Listener`` prints ``heard <content>`` for every message
and ends itself after "near". The world relays in order on one path, so if
"far" had been delivered, the listener would have printed it before "near".
"""

from __future__ import annotations

import math

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.behaviours.simple import CyclicBehaviour, OneShotBehaviour
from world.embodied import EmbodiedAgent


class Walker(EmbodiedAgent):
    async def setup(self) -> None:
        await super().setup()
        self.add_behaviour(_Walk(self))


class Listener(EmbodiedAgent):
    async def setup(self) -> None:
        await super().setup()
        self.add_behaviour(_Listen(self))


class _Walk(OneShotBehaviour):
    def __init__(self, owner: Walker) -> None:
        super().__init__()
        self._owner = owner

    async def _say(self, text: str) -> None:
        await self.send(ACLMessage(Performative.INFORM, receivers=(AID("listener"),), content=text))

    async def run(self) -> None:
        owner = self._owner
        await owner.ams.wait_joined("listener")
        await owner.body.wait_for(lambda p: True)
        await self._say("far")
        owner.body.move_to((100.0, 250.0))
        await owner.body.wait_for(lambda p: math.dist(p.position, (100.0, 100.0)) < 160.0)
        await self._say("near")
        await owner.delete()


class _Listen(CyclicBehaviour):
    def __init__(self, owner: Listener) -> None:
        super().__init__()
        self._owner = owner

    async def run(self) -> None:
        message = await self.receive()
        if message is None:
            return
        content = message.content
        text = content.decode() if isinstance(content, bytes) else str(content)
        print(f"heard {text}", flush=True)
        if text == "near":
            await self._owner.delete()
