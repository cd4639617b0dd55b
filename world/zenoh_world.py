"""The world's zenoh side: the world process's link, and an agent's body link.

This adapter is the only world module that touches zenoh (through the zenoh
engineer's :class:`~agentrt.transport.zenoh_link.ZenohLink`, so keys come from
:class:`~agentrt.transport.zenoh_keys.PlatformKeys` and nowhere else). Keys used,
under ``agentrt/<platform>/``:

* ``outbox/*`` (subscribed): ACL messages embodied agents send; relayed by the
  radio model to ``inbox/<receiver>`` (put);
* ``world/cmd/*`` (subscribed): body commands; ``world/percept/<agent>`` (put):
  one agent's percepts; ``world/clock`` (put): ``step time`` after every step;
* ``alive/world``, ``ams/world``: the world registers itself as agent ``world``.

Access control (who may put or subscribe where) is the router's, configured by
:mod:`world.access`.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import final

from agentrt.acl import codec
from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.clock import Clock
from agentrt.state import AgentState
from agentrt.transport.directory import AMSEntry
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_directory import encode_entry
from agentrt.transport.zenoh_link import RawSample, SampleStream, ZenohLink
from world.access import WORLD_USER
from world.body import Body
from world.clock import WorldClock
from world.scenario import Scenario
from world.server import RunOptions, RunSummary, WorldRunner, decode_clock

__all__ = ["BodyConnection", "decode_acl", "open_body", "serve_world"]

_log = logging.getLogger(__name__)


def decode_acl(payload: bytes) -> tuple[str, tuple[str, ...], str]:
    """Read (sender, receivers, performative) from an ACL payload (the core codec).

    Raises:
        ValueError: the payload is not an ACL message, or has no sender.
    """
    try:
        message = codec.loads(payload)
    except ACLDecodeError as exc:
        raise ValueError(str(exc)) from exc
    if message.sender is None:
        raise ValueError("message has no sender")
    receivers = tuple(dict.fromkeys(r.name for r in message.receivers))
    return message.sender.name, receivers, message.performative.value


@final
class _LinkPort:
    def __init__(self, link: ZenohLink) -> None:
        self._link = link
        self._percept: dict[str, str] = {}  # agent -> key, built once per agent
        self._clock_key = link.keys.world("clock")

    def percept(self, agent: str, payload: bytes) -> None:
        key = self._percept.get(agent)
        if key is None:
            key = self._percept[agent] = self._link.keys.world("percept", agent)
        self._link.put(key, payload)

    def deliver(self, receiver: str, payload: bytes) -> None:
        self._link.put(self._link.keys.inbox(receiver), payload)

    def clock(self, payload: bytes) -> None:
        self._link.put(self._clock_key, payload)


async def serve_world(
    scenario: Scenario,
    scenario_text: str,
    *,
    settings: ZenohSettings,
    platform: str,
    clock: Clock,
    options: RunOptions,
    on_start: Callable[[WorldRunner], None] | None = None,
) -> RunSummary:
    """Run the world on ``platform`` over zenoh until the run ends; close the link.

    Args:
        scenario: The scenario to run.
        scenario_text: Its TOML text (for the recording).
        settings: How to join zenoh (a client of the run's router in radio mode).
        platform: The platform name.
        clock: Paces the run (a real clock in the world process).
        options: Speed, seed, recording, rendering.
        on_start: Called with the runner before the first step, e.g. to wire signal
            handlers to :meth:`WorldRunner.stop`.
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
        entry = AMSEntry(AID(WORLD_USER, platform), AgentState.ACTIVE, link.session_id)
        await link.host(WORLD_USER, lambda: encode_entry(entry))
        link.put(keys.ams(WORLD_USER), encode_entry(entry))
        if on_start is not None:
            on_start(runner)
        return await runner.run()
    finally:
        link.close()


def _outgoing(runner: WorldRunner, link: ZenohLink, sample: RawSample) -> None:
    try:
        sender = link.keys.agent_of(sample.key)
    except ValueError:
        _log.warning("world: sample on unexpected key %r ignored", sample.key)
        return
    runner.outgoing(sender, sample.payload)


@final
@dataclass(frozen=True, slots=True)
class BodyConnection:
    """An agent's body and the world clock it follows, fed by two subscriptions."""

    body: Body
    clock: WorldClock
    _streams: tuple[SampleStream, ...]

    async def aclose(self) -> None:
        """Undeclare the subscriptions (the link itself belongs to the caller)."""
        for stream in self._streams:
            await stream.aclose()


def open_body(link: ZenohLink, name: str, *, sync: bool = False) -> BodyConnection:
    """Wire agent ``name``'s body and world clock to ``link``.

    Subscribes to ``world/percept/<name>`` and ``world/clock`` only (the router's
    rules allow nothing else) and sends commands on ``world/cmd/<name>``.
    """
    keys = link.keys
    cmd_key = keys.world("cmd", name)
    body = Body(name, lambda payload: link.put(cmd_key, payload), sync=sync)
    clock = WorldClock()
    percepts = link.subscribe(keys.world("percept", name))
    percepts.set_handler(lambda s: body.on_percept(s.payload))
    ticks = link.subscribe(keys.world("clock"))
    ticks.set_handler(lambda s: _tick(clock, s))
    return BodyConnection(body, clock, (percepts, ticks))


def _tick(clock: WorldClock, sample: RawSample) -> None:
    try:
        _, time = decode_clock(sample.payload)
    except ValueError:
        _log.warning("world clock: bad sample %r ignored", sample.payload[:40])
        return
    clock.advance_to(time)
