"""``EmbodiedAgent``: an agentrt agent with a body in the world.

Subclass it like :class:`agentrt.Agent` and use ``self.body``::

    class Scout(EmbodiedAgent):
        async def setup(self) -> None:
            await super().setup()
            self.add_behaviour(Patrol())

    class Patrol(CyclicBehaviour):
        async def run(self) -> None:
            body = self.agent.body
            percept = await body.perceive()
            if not percept.objects:
                body.move_to((400.0, 200.0))

The body speaks to the world over the agent's own transport: each command is an
ACL REQUEST to ``world`` (ontology :data:`~world.server.BODY_ONTOLOGY`), sent in
order by an actuator behaviour, and each percept an ACL INFORM from ``world``
(ontology :data:`~world.server.PERCEPT_ONTOLOGY`), routed to a feeder behaviour
that hands it to the body and advances :attr:`EmbodiedAgent.world_clock`. With
radio routing on, both go through the world like every other message, so the
agent needs nothing but its container.

An embodied agent lives as long as its world: after the world's final percept
(the run is over), once its behaviours have taken that percept in,
:meth:`EmbodiedAgent.world_ended` is called, which deletes the agent (its
``takedown`` runs, so it can report what it achieved, and it leaves the platform)
before anyone stops its process.
"""

from __future__ import annotations

import asyncio

from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.acl.template import MessageTemplate
from agentrt.agent import Agent
from agentrt.behaviours.simple import CyclicBehaviour
from agentrt.clock import Clock
from world.body import Body
from world.clock import WorldClock
from world.server import BODY_ONTOLOGY, PERCEPT_ONTOLOGY, WORLD_AGENT

__all__ = ["EmbodiedAgent"]


class EmbodiedAgent(Agent):
    """An agent whose ``body`` moves in the world and whose percepts come from it.

    Args:
        name: The agent's name; the scenario must give it a body of that name.
        sync: The world runs step-synchronously (see :class:`~world.body.Body`).
        world_time: The agent's clock (its behaviours' sleeps, tickers and receive
            timeouts) is :attr:`world_clock`, so it follows the world's simulated
            time, as fast or as slow as the world runs; False keeps the
            container's clock.
        mailbox_size: As for :class:`agentrt.Agent`.
        **arguments: As for :class:`agentrt.Agent`.

    Invariant: ``body`` exists from construction; commands issued before the
    agent starts, or before its first percept (the world may start later), are
    held and sent in order once the world has been heard from.
    """

    def __init__(
        self,
        name: str,
        *,
        sync: bool = False,
        world_time: bool = True,
        mailbox_size: int = 1000,
        **arguments: object,
    ) -> None:
        super().__init__(name, mailbox_size=mailbox_size, **arguments)
        self._world_time = world_time
        self._commands: asyncio.Queue[bytes] = asyncio.Queue()
        self.body = Body(name, self._commands.put_nowait, sync=sync)
        """This agent's body: ``move_to``, ``set_velocity``, ``stop``, ``act``, ``perceive``
        (``reader()`` for each behaviour that reads percepts, when several do)."""
        self.world_clock = WorldClock()
        """Simulated time as of the latest percept (the core's Clock Protocol)."""

    @property
    def clock(self) -> Clock:
        """:attr:`world_clock` when following world time, else the container's clock.

        World time advances with each percept, so its resolution is the sensor
        period (e.g. 0.1 s at 10 Hz); it stands still while the world is paused.
        """
        return self.world_clock if self._world_time else super().clock

    async def world_ended(self) -> None:
        """The world sent its final percept and every behaviour waiting on the body has
        seen it; by default the agent ends (``takedown`` runs, it leaves the platform).

        Override it to keep the agent running without a world.
        """
        await self.delete()

    async def setup(self) -> None:
        """Start the body's feeder and actuator behaviours; call it from overrides."""
        world = AID(WORLD_AGENT)
        self.add_behaviour(
            _PerceptFeeder(self),
            MessageTemplate(ontology=PERCEPT_ONTOLOGY, performative=Performative.INFORM),
        )
        self.add_behaviour(_Actuator(self, world))


class _PerceptFeeder(CyclicBehaviour):
    def __init__(self, owner: EmbodiedAgent) -> None:
        super().__init__(name="percept-feeder")
        self._owner = owner

    async def run(self) -> None:
        message = await self.receive()
        if message is None or message.sender is None or message.sender.name != WORLD_AGENT:
            return
        content = message.content
        payload = content.encode() if isinstance(content, str) else (content or b"")
        body = self._owner.body
        ended = body.ended
        body.on_percept(payload)
        latest = body.latest
        if latest is not None:
            self._owner.world_clock.advance_to(latest.time)
        if body.ended and not ended:
            # on_percept resolved the waiters' futures, which queued their tasks'
            # wake-ups: one yield puts this task behind them, so every behaviour
            # waiting on the body runs up to its next wait (records a method the
            # final percept completed, say) before the agent ends.
            await asyncio.sleep(0)
            await self._owner.world_ended()


class _Actuator(CyclicBehaviour):
    def __init__(self, owner: EmbodiedAgent, world: AID) -> None:
        super().__init__(name="body-actuator")
        self._owner = owner
        self._world = world

    async def run(self) -> None:
        payload = await self._owner._commands.get()
        # Hold commands until the world has shown itself (it may start after us).
        await self._owner.body.wait_for(lambda p: True)
        await self.send(
            ACLMessage(
                Performative.REQUEST,
                receivers=(self._world,),
                content=payload.decode(),
                language="json",
                ontology=BODY_ONTOLOGY,
            )
        )
