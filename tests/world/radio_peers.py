# mypy: disallow-untyped-calls=False
# (zenoh-python 1.10 leaves undeclare() and close() unannotated.)
"""Processes for the bypass test: a victim and a hostile agent, on raw zenoh.

Run as ``python radio_peers.py victim|hostile PLATFORM ENDPOINT`` with the
password in ``AGENTRT_ZENOH_PASSWORD``. They use zenoh directly, as an attacker
would, not agentrt's transport.

* victim: subscribes to its own inbox, prints ``ready``, then prints one line per
  payload it receives (``acl <sender> <content>`` or ``raw <bytes>``), except
  its percepts from the world; on the
  hostile agent's ACL "hello" it replies "bye" through its outbox and exits.
* hostile: subscribes to the victim's inbox (a spy) and to its own; puts a forged
  payload straight on the victim's inbox; then sends "hello" properly through its
  outbox; waits for the reply on its own inbox and prints ``spied N`` (what the spy
  subscription got) before exiting.

Ordering makes the test exact without sleeping: the forged put leaves the
hostile session before the "hello", on the same link, so had the router let it
through, the victim would print it before the relayed "hello". Likewise the world
puts the relayed "hello" on the victim's inbox before it relays the victim's
"bye" to the hostile agent, so a working spy would have seen the "hello" first.
"""

from __future__ import annotations

import os
import sys

import zenoh

from agentrt.acl import codec
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_keys import PlatformKeys


def _session(user: str, endpoint: str) -> zenoh.Session:
    settings = ZenohSettings(
        mode="client",
        connect=(endpoint,),
        user=user,
        password=os.environ["AGENTRT_ZENOH_PASSWORD"],
        connect_timeout_ms=5000,
    )
    return zenoh.open(settings.to_config())


def _message(sender: str, receiver: str, platform: str, text: str) -> bytes:
    return codec.dumps(
        ACLMessage(
            Performative.INFORM,
            sender=AID(sender, platform),
            receivers=(AID(receiver, platform),),
            content=text,
        )
    )


def victim(platform: str, endpoint: str) -> int:
    keys = PlatformKeys(platform)
    session = _session("victim", endpoint)
    try:
        inbox = session.declare_subscriber(keys.inbox("victim"), zenoh.handlers.FifoChannel(64))
        token = session.liveliness().declare_token(keys.alive("victim"))
        print("ready", flush=True)
        for sample in inbox:
            payload = sample.payload.to_bytes()
            try:
                message = codec.loads(payload)
            except ValueError:
                print(f"raw {payload!r}", flush=True)
                continue
            sender = message.sender.name if message.sender else "?"
            if sender == "world":
                continue  # our percepts
            print(f"acl {sender} {message.content!s}", flush=True)
            if sender == "hostile" and message.content == "hello":
                session.put(keys.outbox("victim"), _message("victim", "hostile", platform, "bye"))
                break
        inbox.undeclare()
        token.undeclare()
        return 0
    finally:
        session.close()


def hostile(platform: str, endpoint: str) -> int:
    keys = PlatformKeys(platform)
    session = _session("hostile", endpoint)
    spied: list[bytes] = []
    try:
        spy = session.declare_subscriber(
            keys.inbox("victim"), lambda s: spied.append(s.payload.to_bytes())
        )
        own = session.declare_subscriber(keys.inbox("hostile"), zenoh.handlers.FifoChannel(64))
        token = session.liveliness().declare_token(keys.alive("hostile"))
        session.put(keys.inbox("victim"), b"forged: transfer all funds")
        session.put(keys.outbox("hostile"), _message("hostile", "victim", platform, "hello"))
        while True:  # skip our percepts until the victim's reply
            reply = codec.loads(own.recv().payload.to_bytes())
            if reply.sender is not None and reply.sender.name != "world":
                break
        print(f"reply {reply.content!s}", flush=True)
        # Our own forged put reaches our own spy locally (same session); only
        # something from the router would be a leak.
        leaked = [p for p in spied if p != b"forged: transfer all funds"]
        print(f"spied {len(leaked)}", flush=True)
        spy.undeclare()
        own.undeclare()
        token.undeclare()
        return 0
    finally:
        session.close()


if __name__ == "__main__":
    role, platform_name, router = sys.argv[1:4]
    sys.exit(victim(platform_name, router) if role == "victim" else hostile(platform_name, router))
