"""The world's run loop: step, sense, relay, record, pace; transport-agnostic.

:class:`WorldRunner` owns a :class:`~world.physics.Physics`, a
:class:`~world.radio.Radio` and (optionally) a recorder, and talks to agents only
through a :class:`WorldPort` (the zenoh side in :mod:`world.zenoh_world`, a fake in
tests). Every ACL message an embodied agent sends arrives through
:meth:`WorldRunner.outgoing` (its outbox): a REQUEST to ``world`` with
:data:`BODY_ONTOLOGY` carries a body command, anything else is traffic for the
radio. Both are queued in arrival order and applied at the next step boundary,
never mid-step. Percepts go back as ACL INFORMs from ``world`` with
:data:`PERCEPT_ONTOLOGY`, which the world never relays from an agent.

Each step:

1. apply queued body commands (recorded as inputs) and route queued messages
   through the radio against the current snapshot (recorded as message records);
2. deliver the messages that are due;
3. publish percepts to the agents whose sensor period is due;
4. in step-synchronous mode, wait until every agent sent :class:`Ready` for this
   cycle, or the think-time budget (wall-clock seconds) runs out;
5. step the physics, record the frame, publish the simulation time;
6. end when the goal is met, ``max_time`` passes or :meth:`stop` is called;
7. pace: ``speed`` 1 is real time, 2 twice as fast, 0 as fast as possible.

When the run ends, every agent gets a final percept of the last step
(:attr:`~world.perspective.Percept.final`), whatever its sensor period: it carries
the events of that step (the answer to the action that met the goal, say), and it
tells the agent that no percept follows, so the agent can finish its bookkeeping
and report before its process is stopped.

Pacing sleeps on the injected :class:`~agentrt.clock.Clock`, so a test drives the
loop with a virtual clock and never sleeps.
"""

from __future__ import annotations

import asyncio
import logging
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol, final

import numpy as np

from agentrt.clock import Clock
from world._exceptions import ActionError
from world.actions import Ready, decode_command
from world.perspective import encode_percept, perceive_all
from world.physics import Physics, goal_reached
from world.radio import MessageRecord, Radio
from world.recorder import Recorder
from world.scenario import Scenario
from world.snapshot import Snapshot

__all__ = [
    "BODY_ONTOLOGY",
    "MessageDecoder",
    "MessageView",
    "PERCEPT_ONTOLOGY",
    "WORLD_AGENT",
    "RunOptions",
    "RunSummary",
    "WorldPort",
    "WorldRunner",
    "encode_clock",
    "decode_clock",
]

_log = logging.getLogger(__name__)


class WorldPort(Protocol):
    """Where the world's outputs go. Called on the loop; must not block."""

    def percept(self, agent: str, payload: bytes) -> None:
        """Send a percept (see :func:`~world.perspective.encode_percept`) to ``agent``
        only, as an ACL INFORM from ``world`` with :data:`PERCEPT_ONTOLOGY`."""
        ...

    def deliver(self, receiver: str, payload: bytes) -> None:
        """Put an ACL message (as sent) on ``receiver``'s inbox."""
        ...

    def clock(self, payload: bytes) -> None:
        """Publish the simulation time (see :func:`encode_clock`)."""
        ...


WORLD_AGENT = "world"
"""The world's agent name: in the AMS, and the receiver of body commands."""

BODY_ONTOLOGY = "agentrt-world-body"
"""Ontology of an agent's ACL REQUEST to ``world`` carrying one body command."""

PERCEPT_ONTOLOGY = "agentrt-world-percept"
"""Ontology of the world's ACL INFORM carrying one percept; only the world sends it."""


@dataclass(frozen=True, slots=True)
class MessageView:
    """What the world reads from an ACL message on an outbox.

    Attributes:
        sender: The sending agent's name.
        receivers: The addressed agents' names, without duplicates, in order.
        performative: The performative's wire name.
        ontology: The message's ontology, if any.
        content: The content as bytes (UTF-8 for text).
    """

    sender: str
    receivers: tuple[str, ...]
    performative: str
    ontology: str | None
    content: bytes


MessageDecoder = Callable[[bytes], MessageView]
"""Reads a :class:`MessageView` from an ACL payload; raises ValueError for bytes
that are not a message."""


@dataclass(frozen=True, slots=True)
class RunOptions:
    """How a run is paced, seeded and recorded.

    Attributes:
        speed: Simulated seconds per clock second; 0 runs as fast as possible.
        seed: Overrides the scenario's seed when given.
        sync: Step-synchronous mode (percepts, then wait for Ready or think time).
        think_time: Sync mode budget per cycle, in wall-clock seconds.
        record: Write the run (frames, inputs, messages) to this JSON Lines file.
        record_every: Record every n-th frame (inputs and messages are always kept).
        render: Write an animated GIF of the run here at the end.
        render_fps: Frames per second of simulated time in the GIF.
        step_in_thread: Step the physics in a worker thread so the loop keeps
            serving messages meanwhile (the world process does). Off for runs on
            a virtual clock, which must not wait on threads.
    """

    speed: float = 1.0
    seed: int | None = None
    sync: bool = False
    think_time: float = 0.5
    record: Path | None = None
    record_every: int = 1
    render: Path | None = None
    render_fps: float = 15.0
    step_in_thread: bool = False


@dataclass(frozen=True, slots=True)
class RunSummary:
    """What a run achieved.

    Attributes:
        goal_met: The scenario's goal held at the end.
        steps: Physics steps taken.
        time: Simulated seconds.
        positions: Final position of each agent.
        messages: How many message deliveries had each outcome.
        stopped: The run was stopped from outside before its end.
    """

    goal_met: bool
    steps: int
    time: float
    positions: dict[str, tuple[float, float]]
    messages: dict[str, int] = field(default_factory=dict)
    stopped: bool = False

    def lines(self) -> list[str]:
        """A human summary, one line per fact."""
        head = "goal met" if self.goal_met else ("stopped" if self.stopped else "goal NOT met")
        out = [f"world: {head} after {self.time:.2f} s simulated ({self.steps} steps)"]
        for name, (x, y) in self.positions.items():
            out.append(f"world: {name} at ({x:.1f}, {y:.1f})")
        counts = ", ".join(f"{n} {k}" for k, n in sorted(self.messages.items())) or "none"
        out.append(f"world: messages: {counts}")
        return out

    def to_json(self) -> dict[str, object]:
        """The summary as JSON-ready values (for the recording's end record)."""
        return {
            "goal_met": self.goal_met,
            "steps": self.steps,
            "time": self.time,
            "positions": {k: list(v) for k, v in self.positions.items()},
            "messages": dict(self.messages),
            "stopped": self.stopped,
        }


def encode_clock(step: int, time: float) -> bytes:
    """The ``world/clock`` payload: ``step time`` as ASCII (exact float repr)."""
    return f"{step} {time!r}".encode()


def decode_clock(payload: bytes) -> tuple[int, float]:
    """Parse a ``world/clock`` payload.

    Raises:
        ValueError: the payload is not ``step time``.
    """
    step, time = payload.decode("ascii").split(" ")
    return int(step), float(time)


@final
class WorldRunner:
    """Runs one scenario to its end (see the module docstring for the cycle).

    :meth:`stop` (from a signal handler, a pipe callback, a test) ends the run
    after the current step.
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        scenario_text: str,
        port: WorldPort,
        clock: Clock,
        decode_message: MessageDecoder,
        options: RunOptions | None = None,
    ) -> None:
        self.scenario = scenario
        self.options = options if options is not None else RunOptions()
        seed = self.options.seed if self.options.seed is not None else scenario.world.seed
        self.physics = Physics(scenario)
        self.radio = Radio(scenario.comms, scenario.world.dt, np.random.default_rng(seed))
        self._seed = seed
        self._text = scenario_text
        self._port = port
        self._clock = clock
        self._decode = decode_message
        self._commands: list[tuple[str, bytes]] = []
        self._outgoing: list[tuple[MessageView, tuple[str, ...], bytes]] = []
        self._names = frozenset(a.name for a in scenario.agents)
        dt = scenario.world.dt
        self._periods = {
            a.name: max(1, round(1 / ((a.sensor_rate or scenario.world.sensor_rate) * dt)))
            for a in scenario.agents
        }
        self._cycle = min(self._periods.values(), default=1)
        self._ready: set[str] = set()
        self._all_ready = asyncio.Event()
        self._stop = asyncio.Event()
        self._counts: dict[str, int] = {}
        self._frames: list[Snapshot] = []
        self._messages: list[MessageRecord] = []
        self._render_every = max(1, round(1 / (self.options.render_fps * dt)))

    def command(self, agent: str, payload: bytes) -> None:
        """Queue a body command from ``agent`` (checked at the step boundary; bad bytes
        are logged there and dropped)."""
        if agent not in self._names:
            _log.warning("world: command for unknown agent %r ignored", agent)
            return
        self._commands.append((agent, payload))
        if self.options.sync:
            self._note_ready(agent, payload)

    def outgoing(self, sender: str, payload: bytes) -> None:
        """Take an ACL message that ``sender`` published on its outbox.

        A body command (a REQUEST to ``world`` with :data:`BODY_ONTOLOGY`) is queued
        as a command; copies for other receivers are queued for the radio. Bad
        bytes, a forged sender and forged percepts are logged and dropped.
        """
        try:
            view = self._decode(payload)
        except ValueError as exc:
            _log.warning("world: undecodable message on outbox/%s dropped: %s", sender, exc)
            return
        if view.sender != sender:
            _log.warning(
                "world: message on outbox/%s claims sender %r; dropped", sender, view.sender
            )
            return
        if view.ontology == PERCEPT_ONTOLOGY:
            _log.warning("world: %s sent a message with the percept ontology; dropped", sender)
            return
        if WORLD_AGENT in view.receivers and view.ontology == BODY_ONTOLOGY:
            self.command(sender, view.content)
        others = tuple(r for r in view.receivers if r != WORLD_AGENT)
        if others:
            self._outgoing.append((view, others, payload))

    def stop(self) -> None:
        """End the run after the current step (idempotent); ends a sync-mode wait too."""
        self._stop.set()
        self._all_ready.set()

    async def run(self) -> RunSummary:
        """Run until the goal, ``max_time`` or :meth:`stop`; return the summary."""
        recorder = self._open_recorder()
        try:
            summary = await self._loop(recorder)
            if recorder is not None:
                recorder.end(summary.to_json())
        finally:
            if recorder is not None:
                recorder.close()
        if self.options.render is not None and self._frames:
            await asyncio.to_thread(self._render, self.options.render)
        return summary

    async def _loop(self, recorder: Recorder | None) -> RunSummary:
        physics = self.physics
        snapshot = physics.snapshot()
        self._keep_frame(snapshot, recorder)
        max_steps = math.ceil(self.scenario.world.max_time / physics.dt - 1e-9)
        start = self._clock.now()
        goal = False
        while not self._stop.is_set():
            self._apply_commands(recorder)
            self._route_messages(snapshot, recorder)
            for receiver, payload in self.radio.due(snapshot.step):
                self._port.deliver(receiver, payload)
            self._publish_percepts(snapshot)
            if self.options.sync and snapshot.step % self._cycle == 0:
                await self._await_ready()
            if self.options.step_in_thread:
                # Only this task touches the physics; the loop meanwhile just queues.
                snapshot = await asyncio.to_thread(self._advance)
            else:
                snapshot = self._advance()
            self._keep_frame(snapshot, recorder)
            self._port.clock(encode_clock(snapshot.step, snapshot.time))
            goal = goal_reached(self.scenario, snapshot)
            if goal or snapshot.step >= max_steps:
                break
            if self.options.speed > 0:
                await self._clock.sleep_until(start + snapshot.time / self.options.speed)
            else:
                await asyncio.sleep(0)
        self._publish_percepts(snapshot, final=True)
        return RunSummary(
            goal_met=goal,
            steps=snapshot.step,
            time=snapshot.time,
            positions={
                name: (float(x), float(y))
                for name, (x, y) in zip(snapshot.agents, snapshot.positions.tolist(), strict=True)
            },
            messages=dict(self._counts),
            stopped=self._stop.is_set() and not goal,
        )

    def _advance(self) -> Snapshot:
        self.physics.step()
        return self.physics.snapshot()

    def _apply_commands(self, recorder: Recorder | None) -> None:
        queue, self._commands = self._commands, []
        for agent, payload in queue:
            try:
                command = decode_command(payload)
            except ActionError as exc:
                _log.warning("world: bad command from %s: %s", agent, exc)
                continue
            if isinstance(command, Ready):
                continue
            if recorder is not None:
                recorder.input(self.physics.steps, agent, command)
            self.physics.submit(agent, command)

    def _route_messages(self, snapshot: Snapshot, recorder: Recorder | None) -> None:
        queue, self._outgoing = self._outgoing, []
        for view, receivers, payload in queue:
            for record in self.radio.send(
                snapshot, view.sender, receivers, view.performative, payload
            ):
                self._counts[record.outcome.value] = self._counts.get(record.outcome.value, 0) + 1
                self._messages.append(record)
                if recorder is not None:
                    recorder.message(record)
                if not record.outcome.arrives:
                    _log.info(
                        "world: %s -> %s %s", view.sender, record.receiver, record.outcome.value
                    )

    def _publish_percepts(self, snapshot: Snapshot, *, final: bool = False) -> None:
        """Percepts of ``snapshot`` to the agents whose sensor period is due (all when
        ``final``: the run is over, and the events still pending go with it)."""
        due = [
            i
            for i, name in enumerate(snapshot.agents)
            if final or snapshot.step % self._periods[name] == 0
        ]
        if not due:
            return
        perception = perceive_all(snapshot)
        for i in due:
            name = snapshot.agents[i]
            percept = perception.percept(i, self.physics.take_events(name), final=final)
            self._port.percept(name, encode_percept(percept))

    async def _await_ready(self) -> None:
        self._ready.clear()
        self._all_ready.clear()
        try:
            async with asyncio.timeout(self.options.think_time):
                await self._all_ready.wait()
        except TimeoutError:
            _log.debug("world: think time over; missing %s", sorted(self._names - self._ready))

    def _note_ready(self, agent: str, payload: bytes) -> None:
        try:
            command = decode_command(payload)
        except ActionError:
            return
        if isinstance(command, Ready) and command.step >= self.physics.steps:
            self._ready.add(agent)
            if self._ready >= self._names:
                self._all_ready.set()

    def _open_recorder(self) -> Recorder | None:
        if self.options.record is None:
            return None
        return Recorder(
            self.options.record, scenario_text=self._text, seed=self._seed, dt=self.physics.dt
        )

    def _keep_frame(self, snapshot: Snapshot, recorder: Recorder | None) -> None:
        if recorder is not None and snapshot.step % max(1, self.options.record_every) == 0:
            recorder.frame(snapshot)
        if self.options.render is not None and snapshot.step % self._render_every == 0:
            self._frames.append(snapshot)

    def _render(self, path: Path) -> None:
        from world.render import Renderer, write_gif  # adapter, imported only when rendering

        renderer = Renderer(self.scenario)
        images = (renderer.frame(snap, self._messages) for snap in self._frames)
        write_gif(images, path, fps=self.options.render_fps)
