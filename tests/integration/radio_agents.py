# mypy: disallow-untyped-calls=False
# (zenoh-python 1.10 leaves undeclare() and close() unannotated.)
"""Agents for the booted radio-gate test: a victim and a hostile agent.

Both are listed in a boot file with a ``[world]`` table, so ``agentrt boot`` runs
each as its own zenoh user behind the run's router. They report on stdout (which
boot's children share with boot), one line per event:

* ``Victim`` prints ``victim heard SENDER CONTENT`` for every message it gets
  (except its percepts from the world) and answers "hello" with "bye" the normal
  agentrt way (through its outbox and the world).
* ``Hostile`` waits until the victim is live, then opens a zenoh session of its
  own with its own credentials (all an attacker in the process has), subscribes
  to the victim's inbox (a spy), puts a forged ACL message straight on the
  victim's inbox, then puts a proper "hello" on its own outbox; when the
  victim's reply reaches its own inbox it prints ``hostile got CONTENT, spied N``.

Ordering makes the outcome exact without sleeping: the forged put leaves the
session before the "hello" on the same link, so had the router let it through,
the victim would hear it before the relayed "hello"; and the world relays
"hello" to the victim's inbox before it relays the victim's "bye", so a working
spy, on the same link as the hostile's own inbox, would have seen it first.
"""

from __future__ import annotations

import asyncio
import os

import zenoh

from agentrt import ACLMessage, Agent, CyclicBehaviour, OneShotBehaviour, Performative
from agentrt.acl import AID, codec
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_keys import PlatformKeys

WORLD = "world"


class Listen(CyclicBehaviour):
    """Prints what the victim hears; answers "hello" with "bye"."""

    async def run(self) -> None:
        msg = await self.receive()
        if msg is None or msg.sender is None or msg.sender.name == WORLD:
            return
        print(f"victim heard {msg.sender.name} {msg.content!s}", flush=True)
        if msg.content == "hello":
            await self.send(msg.create_reply(Performative.INFORM, "bye"))


class Victim(Agent):
    """An ordinary agent on the radio."""

    async def setup(self) -> None:
        self.add_behaviour(Listen())


class Attack(OneShotBehaviour):
    """The bypass attempt, then the proper exchange (see the module docstring)."""

    async def run(self) -> None:
        me = self.agent.aid
        platform = me.platform or ""
        victim = str(self.agent.arguments["victim"])
        keys = PlatformKeys(platform)
        settings = ZenohSettings(
            mode="client",
            connect=(str(self.agent.arguments["router"]),),
            user=me.name,
            password=os.environ["AGENTRT_ZENOH_PASSWORD"],
            connect_timeout_ms=10_000,
        )
        await self.agent.ams.wait_joined(victim)  # its inbox is subscribed by then
        session = await asyncio.to_thread(zenoh.open, settings.to_config())
        try:
            spy = session.declare_subscriber(keys.inbox(victim), zenoh.handlers.FifoChannel(64))
            own = session.declare_subscriber(keys.inbox(me.name), zenoh.handlers.FifoChannel(64))
            forged = _message(me, AID(victim, platform), "forged")
            session.put(keys.inbox(victim), forged)
            session.put(keys.outbox(me.name), _message(me, AID(victim, platform), "hello"))
            reply = await asyncio.to_thread(_reply, own)
            # Our own forged put reaches our own spy locally (same session); only
            # a sample from the router would be a leak.
            leaked = [s for s in iter(spy.try_recv, None) if s.payload.to_bytes() != forged]
            print(f"hostile got {reply.content!s}, spied {len(leaked)}", flush=True)
            spy.undeclare()
            own.undeclare()
        finally:
            session.close()


class Hostile(Agent):
    """Tries to write to and read another agent's inbox directly; args: victim, router."""

    async def setup(self) -> None:
        self.add_behaviour(Attack())


def _message(sender: AID, receiver: AID, text: str) -> bytes:
    return codec.dumps(
        ACLMessage(Performative.INFORM, sender=sender, receivers=(receiver,), content=text)
    )


def _reply(inbox: zenoh.Subscriber[zenoh.handlers.Handler[zenoh.Sample]]) -> ACLMessage:
    """The first message on ``inbox`` that is not a percept from the world."""
    while True:
        message = codec.loads(inbox.recv().payload.to_bytes())
        if message.sender is not None and message.sender.name != WORLD:
            return message
