"""The world's zenoh side: the world process's link, and an agent's body link.

This adapter is the only world module that touches zenoh (through the zenoh
engineer's :class:`~agentrt.transport.zenoh_link.ZenohLink`, so keys come from
:class:`~agentrt.transport.zenoh_keys.PlatformKeys` and nowhere else). Keys used,
under ``agentrt/<platform>/``:

* ``outbox/*`` (subscribed): every ACL message an embodied agent sends, body
  commands to ``world`` included; the rest is relayed by the radio model to
  ``inbox/<receiver>`` (put);
* ``inbox/<agent>`` (put): relayed messages, and the agent's percepts as ACL
  INFORMs from ``world``;
* ``world/clock`` (put): ``step time`` after every step, for tools and observers;
* ``alive/world``, ``ams/world``: the world registers itself as agent ``world``.

Body commands and percepts travel as ACL messages so an agent needs nothing but
its container's transport: no second session, and the router's rules stay as
small as "put on your own outbox, hear your own inbox".

After a run that ended by itself (goal or ``max_time``), the world waits (at most
:data:`LEAVE_GRACE_S`) until the scenario's agents have left the platform: told by
the final percept that the run is over, they report and end
(:meth:`~world.embodied.EmbodiedAgent.world_ended`), and a world that exited at
once would have ``agentrt boot`` stop them first.

Access control (who may put or subscribe where) is the router's, configured by
:mod:`world.access`.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable, Iterable
from typing import Final, final

from agentrt.acl import codec
from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.clock import Clock
from agentrt.state import AgentState
from agentrt.transport.directory import AMSEntry
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_directory import encode_entry
from agentrt.transport.zenoh_link import Presence, RawSample, ZenohLink
from world.access import WORLD_USER
from world.scenario import Scenario
from world.server import (
    PERCEPT_ONTOLOGY,
    WORLD_AGENT,
    MessageView,
    RunOptions,
    RunSummary,
    WorldRunner,
)

__all__ = ["LEAVE_GRACE_S", "decode_acl", "serve_world"]

_log = logging.getLogger(__name__)

LEAVE_GRACE_S: Final = 10.0
"""Wall-clock seconds the world waits after its run for the agents to leave."""


def decode_acl(payload: bytes) -> MessageView:
    """Read the routing facts of an ACL payload (the core codec).

    Raises:
        ValueError: the payload is not an ACL message, or has no sender.
    """
    try:
        message = codec.loads(payload)
    except ACLDecodeError as exc:
        raise ValueError(str(exc)) from exc
    if message.sender is None:
        raise ValueError("message has no sender")
    content = message.content
    raw = content.encode() if isinstance(content, str) else (content or b"")
    return MessageView(
        sender=message.sender.name,
        receivers=tuple(dict.fromkeys(r.name for r in message.receivers)),
        performative=message.performative.value,
        ontology=message.ontology,
        content=raw,
    )


@final
class _LinkPort:
    def __init__(self, link: ZenohLink) -> None:
        self._link = link
        self._clock_key = link.keys.world("clock")

    def percept(self, agent: str, payload: bytes) -> None:
        platform = self._link.keys.platform
        message = ACLMessage(
            Performative.INFORM,
            sender=AID(WORLD_AGENT, platform),
            receivers=(AID(agent, platform),),
            content=payload.decode(),
            language="json",
            ontology=PERCEPT_ONTOLOGY,
        )
        self._link.put(self._link.keys.inbox(agent), codec.dumps(message))

    def deliver(self, receiver: str, payload: bytes) -> None:
        self._link.put(self._link.keys.inbox(receiver), payload)

    def clock(self, payload: bytes) -> None:
        self._link.put(self._clock_key, payload)


@final
class _LiveAgents:
    """Which of the scenario's agents are live on the platform (liveliness tokens).

    Invariant: :attr:`_gone` is set exactly when none of them is live.
    """

    def __init__(self, names: Iterable[str]) -> None:
        self._names = frozenset(names)
        self._live: set[str] = set()
        self._gone = asyncio.Event()
        self._gone.set()

    def note(self, presence: Presence) -> None:
        if presence.agent not in self._names:
            return
        if presence.joined:
            self._live.add(presence.agent)
            self._gone.clear()
        else:
            self._live.discard(presence.agent)
            if not self._live:
                self._gone.set()

    async def all_left(self, grace: float) -> None:
        """Return once none is live, or after ``grace`` seconds (logging who stayed)."""
        try:
            async with asyncio.timeout(grace):
                await self._gone.wait()
        except TimeoutError:
            _log.info("world: %s still live %g s after the run", sorted(self._live), grace)


async def serve_world(
    scenario: Scenario,
    scenario_text: str,
    *,
    settings: ZenohSettings,
    platform: str,
    clock: Clock,
    options: RunOptions,
    on_start: Callable[[WorldRunner], None] | None = None,
    leave_grace: float = LEAVE_GRACE_S,
) -> RunSummary:
    """Run the world on ``platform`` over zenoh until the run ends; close the link.

    Unless stopped from outside, returns once the scenario's agents have left the
    platform after the run (see the module docstring), or ``leave_grace`` seconds
    after it at the latest.

    Args:
        scenario: The scenario to run.
        scenario_text: Its TOML text (for the recording).
        settings: How to join zenoh (a client of the run's router in radio mode).
        platform: The platform name.
        clock: Paces the run (a real clock in the world process).
        options: Speed, seed, recording, rendering.
        on_start: Called with the runner before the first step, e.g. to wire signal
            handlers to :meth:`WorldRunner.stop`.
        leave_grace: Wall-clock seconds to wait for the agents to leave.
    """
    link = await ZenohLink.open(settings, platform)
    try:
        runner = WorldRunner(
            scenario,
            scenario_text=scenario_text,
            port=_LinkPort(link),
            clock=clock,
            decode_message=decode_acl,
            options=options,
        )
        keys = link.keys
        cmd_prefix = keys.world("cmd") + "/"
        commands = link.subscribe(cmd_prefix + "*")
        commands.set_handler(lambda s: runner.command(s.key.removeprefix(cmd_prefix), s.payload))
        outboxes = link.subscribe(keys.all("outbox"))
        outboxes.set_handler(lambda s: _outgoing(runner, link, s))
        live = _LiveAgents(a.name for a in scenario.agents)
        link.watch_presence().set_handler(live.note)
        entry = AMSEntry(AID(WORLD_USER, platform), AgentState.ACTIVE, link.session_id)
        await link.host(WORLD_USER, lambda: encode_entry(entry))
        link.put(keys.ams(WORLD_USER), encode_entry(entry))
        if on_start is not None:
            on_start(runner)
        summary = await runner.run()
        if not summary.stopped:  # stopped from outside: whoever stops it stops them too
            await live.all_left(leave_grace)
        return summary
    finally:
        link.close()


def _outgoing(runner: WorldRunner, link: ZenohLink, sample: RawSample) -> None:
    try:
        sender = link.keys.agent_of(sample.key)
    except ValueError:
        _log.warning("world: sample on unexpected key %r ignored", sample.key)
        return
    runner.outgoing(sender, sample.payload)
