"""Robot Rescue: police, fire brigade and ambulance save the civilians of building 1.

The paper's second scenario (its figures 2 to 5). Each agent holds its own TAEMS
structure (``rescue-<role>.ttaems`` beside this file), schedules it with
:func:`scheduler.schedule`, executes the scheduled methods through its body and
coordinates with the collaboration toolkit over ACL:

* The ambulance's pickup is enabled by Police-A's clearing of road B and by the
  Fire-Brigade's extinguishing of building 1 (nonlocal placeholders in its
  structure). It asks for both as commitments with a
  :class:`~scheduler.behaviours.HelpRequester` (``jointly``: each alone is worth
  nothing); the helpers grant them with a :class:`~scheduler.behaviours.HelpResponder`.
* Structures follow the world: a police agent that perceives a blockade it has no
  task for adds ``Clear-<blockade>`` to its structure and re-plans; before every
  plan, each method's duration is the travel time from where the agent is plus
  its work time, and after it ran, the observed duration is learnt.
* Radios reach only so far (the paper's third challenge). The Fire-Brigade is out
  of the ambulance's comm range at the start, so its call for proposals goes
  unanswered. The ambulance's choice, logged as ``no answer ... moving into comm
  range and asking again``: drive towards the incident (its first route point)
  and retry, up to ``tries`` times. It never relies on a helper's word that the
  work is done: it waits at each route point until it no longer perceives the
  blockade or fire it depends on.

The run ends when both civilians are at the hospital (the world's goal). Each
method spends its work time on the spot before its world action, so it ends with
the world's answer to that action: the world's final percept carries the answer
to the drop that met the goal, and every agent then reports what it achieved and
ends (:meth:`~world.embodied.EmbodiedAgent.world_ended`), in one process as across
processes.

Across processes (each agent and the world in its own, radio routing on)::

    agentrt boot --agents scenarios/rescue.toml

In one process, on a virtual clock, deterministic (what the tests run)::

    python scenarios/rescue.py [--render rescue.gif]
"""

from __future__ import annotations

import asyncio
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

import taems
from agentrt.behaviours.simple import OneShotBehaviour
from agentrt.transport.directory import AMSEventKind
from scheduler.behaviours import HelpRequester, HelpResponder, Planner, RunIn, inline
from scheduler.collaboration import Verdict
from scheduler.criteria import Criteria
from scheduler.result import Schedule
from taems import load as taems_load
from taems.model import Method, Outcome, Structure
from taems.update import add_node, learn_outcome, update_outcome
from world.embodied import EmbodiedAgent
from world.perspective import Percept

__all__ = [
    "CRITERIA",
    "DISPATCH",
    "ROUTE",
    "WORK_TIME",
    "ActRecord",
    "Ambulance",
    "Done",
    "RescueAgent",
    "RescueConfig",
    "act_line",
    "main",
    "report_line",
    "run",
    "team",
]

HERE = Path(__file__).resolve().parent
T = TypeVar("T")

CRITERIA = Criteria(quality=0.5, duration=0.4, cost=0.1)
"""Every agent's criteria: the paper's weights."""

DISPATCH: dict[str, tuple[float, float]] = {
    "Road-A-Blockade": (250.0, 250.0),
    "Road-B-Blockade": (450.0, 200.0),
    "Building-1-Fire": (630.0, 200.0),
    "Building-1": (630.0, 200.0),
    "Hospital": (70.0, 200.0),
}
"""Where things are, as the dispatch centre tells every agent: a destination before
the agent perceives it (a perceived position always wins)."""

WORK_TIME = {"Clear": 2.0, "Extinguish": 3.0, "Pickup": 1.0, "Deliver": 1.0}
"""Seconds of work each kind of method takes once its agent is on the spot."""

_ACTION = {"Clear": "clear", "Extinguish": "extinguish"}
_ARRIVED = 4.0  # m: close enough to a move target
_STUCK_SPEED = 1.0  # m/s: below this after moving, a move is over (a solid object)
_NEVER_MOVED = 5.0  # s: a move that never got going is over too


@dataclass(frozen=True, slots=True)
class ActRecord:
    """One scenario action an agent performed, as the world answered it.

    Attributes:
        agent: Who acted.
        time: World time of the percept that carried the answer.
        action: The scenario action (``clear``, ``pick_up``...).
        target: The object acted on.
        ok: Whether the world carried it out.
    """

    agent: str
    time: float
    action: str
    target: str
    ok: bool


@dataclass(frozen=True, slots=True)
class Done:
    """One method an agent executed.

    Attributes:
        agent: Who ran it.
        method: The TAEMS method.
        start: World time it started.
        finish: World time it ended.
        ok: Whether its world actions succeeded.
    """

    agent: str
    method: str
    start: float
    finish: float
    ok: bool


def report_line(done: Done) -> str:
    """The summary line of ``done``, also parsed back by the tests.

    >>> report_line(Done("Police-A", "Clear-Road-B-Blockade", 1.0, 4.25, True))
    'rescue: Police-A Clear-Road-B-Blockade 1.00-4.25 ok'
    """
    status = "ok" if done.ok else "failed"
    return f"rescue: {done.agent} {done.method} {done.start:.2f}-{done.finish:.2f} {status}"


def act_line(act: ActRecord) -> str:
    """The summary line of ``act``, also parsed back by the tests.

    >>> act_line(ActRecord("Ambulance", 9.5, "pick_up", "Civilian-1", True))
    'rescue: Ambulance at 9.50 pick_up Civilian-1 ok'
    """
    status = "ok" if act.ok else "failed"
    return f"rescue: {act.agent} at {act.time:.2f} {act.action} {act.target} {status}"


class RescueAgent(EmbodiedAgent):
    """A rescue robot: plans its TAEMS structure, executes it, helps when asked.

    Args:
        name: The agent's name, also its TAEMS agent label and its body's name.
        taems: Its structure's file, relative to this folder.
        speed: Its body's top speed (m/s), for travel-time estimates.
        discovers: Object kinds that become ``Clear-<object>`` tasks under
            ``Clear-Roads`` when perceived (a police agent: ``["blockade"]``).
        inline_planning: Plan on the loop (a virtual clock) instead of a thread.
        announce: Print each action's line as it happens, and the summary when
            the agent ends (a process of its own); otherwise :func:`run` collects
            the summaries.
        sync: As for :class:`~world.embodied.EmbodiedAgent`.

    Invariant: :attr:`planner` is the one owner of the structure, commitments and
    plan; :attr:`done` lists executed methods in the order they ended.
    """

    def __init__(
        self,
        name: str,
        *,
        taems: str,
        speed: float = 60.0,
        discovers: Sequence[str] = (),
        inline_planning: bool = False,
        announce: bool = True,
        sync: bool = False,
    ) -> None:
        super().__init__(name, sync=sync)
        run_in: RunIn = inline if inline_planning else _thread
        structure = taems_load(HERE / taems)
        self.planner = Planner(structure, CRITERIA, agent=name, run_in=run_in)
        self.speed = float(speed)
        self.discovers = tuple(discovers)
        self.announce = announce
        self.done: list[Done] = []
        self.acts: list[ActRecord] = []
        self.running: tuple[str, float] | None = None
        """The method being executed and its start time, if any."""
        self.plans: list[tuple[Structure, Schedule | None]] = []
        """Every plan this agent made itself, with the structure it planned."""
        self.planned = asyncio.Event()
        """Set once the first plan is made (durations estimated from the world)."""
        self.responder = HelpResponder(self.planner, name="help-responder")

    async def setup(self) -> None:
        """Start the body, the helper's side of the toolkit and the executor."""
        await super().setup()
        self.responder.start(self)
        self.add_behaviour(_Execute(self))

    async def takedown(self) -> None:
        """Print what this agent did and the quality it achieved (when announcing)."""
        if self.announce:
            for line in self.report():
                _say(line)

    def report(self) -> list[str]:
        """The agent's summary: its actions, its executed methods, the quality achieved."""
        quality = self.achieved_quality()
        planned = self.planner.plan.quality if self.planner.plan is not None else 0.0
        lines = [] if self.announce else [act_line(a) for a in self.acts]
        lines += [report_line(d) for d in self.done]
        if self.running is not None:
            method, start = self.running
            lines.append(f"rescue: {self.name} {method} {start:.2f}- running when the run ended")
        return [
            *lines,
            f"rescue: {self.name} quality achieved {quality:g} by the methods finished"
            f" (last plan {planned:g})",
        ]

    def achieved_quality(self) -> float:
        """Expected quality of what ran, by ``taems.evaluate`` with the observed runs."""
        ran = [d for d in self.done if d.ok]
        if not ran:
            return 0.0
        structure = self.planner.structure
        observed = {
            d.method: taems.Observed(
                start=d.start,
                quality=structure.index.max_quality(d.method),
                cost=structure.index.methods[d.method].cost.expected,
                duration=d.finish - d.start,
            )
            for d in ran
        }
        result = taems.evaluate(
            structure,
            [(d.method, d.start) for d in ran],
            commitments=self.planner.commitments,
            executed=observed,
        )
        return result.expected_quality

    # -- the world ---------------------------------------------------------------

    def site(self, name: str) -> tuple[float, float] | None:
        """Where object ``name`` is: perceived if in sight, else from :data:`DISPATCH`."""
        latest = self.body.latest
        if latest is not None:
            for seen in latest.objects:
                if seen.name == name:
                    return seen.position
        return DISPATCH.get(name)

    def travel_time(self, target: tuple[float, float]) -> float:
        """Seconds to drive straight from here to ``target`` at top speed."""
        latest = self.body.latest
        here = latest.position if latest is not None else target
        return math.dist(here, target) / self.speed

    async def next_percept(self, after: Percept | None = None) -> Percept:
        """The first percept newer than ``after`` (the latest one when None).

        Several behaviours wait on percepts at once, so none uses
        :meth:`~world.body.Body.perceive` (one reader's bookkeeping): each keeps
        its own place.
        """
        last = after if after is not None else self.body.latest
        step = last.step if last is not None else -1
        return await self.body.wait_for(lambda p: p.step > step)

    async def go(self, target: tuple[float, float]) -> Percept:
        """Drive to ``target``; done there, or once stopped against something solid.

        Stopped means slower than :data:`_STUCK_SPEED` after having moved (the
        command may reach the world a while after it is given), or not moving at
        all for :data:`_NEVER_MOVED` seconds.
        """
        self.body.move_to(target)
        percept = await self.next_percept()
        start, moved = percept.time, False
        while True:
            percept = await self.next_percept(percept)
            if math.dist(percept.position, target) <= _ARRIVED:
                return percept
            speed = math.hypot(*percept.velocity)
            moved = moved or speed >= 5 * _STUCK_SPEED
            if speed < _STUCK_SPEED and (moved or percept.time - start > _NEVER_MOVED):
                return percept

    async def work(self, seconds: float) -> Percept:
        """Spend ``seconds`` of world time on the spot."""
        self.body.stop()
        percept = await self.next_percept()
        until = percept.time + seconds
        while True:
            percept = await self.next_percept(percept)
            if percept.time >= until - 1e-9:
                return percept

    async def act(self, action: str, target: str) -> bool:
        """Perform scenario ``action`` on ``target`` and wait for the world's answer."""
        before = len(self.body.events)
        self.body.act(action, target)
        prefix = f"act {action} {target} "
        await self.body.wait_for(
            lambda _: any(e.startswith(prefix) for e in self.body.events[before:])
        )
        answer = next(e for e in self.body.events[before:] if e.startswith(prefix))
        when = self.body.latest.time if self.body.latest is not None else 0.0
        record = ActRecord(self.name, when, action, target, answer.endswith(" ok"))
        self.acts.append(record)
        if self.announce:
            _say(act_line(record))
        if not answer.endswith(" ok"):
            self.log.warning("action failed", answer=answer)
        return answer.endswith(" ok")

    # -- TAEMS -----------------------------------------------------------------

    def destination(self, method: str) -> tuple[float, float] | None:
        """Where ``method`` is carried out (its object), or None when unknown."""
        verb, _, thing = method.partition("-")
        if verb in _ACTION:
            return self.site(thing)
        return None

    def discover(self, percept: Percept) -> bool:
        """Add a ``Clear-<object>`` task for each newly perceived object of a kind this
        agent handles; True when the structure changed."""
        structure = self.planner.structure
        changed = False
        for seen in percept.objects:
            label = f"Clear-{seen.name}"
            if seen.kind not in self.discovers or label in structure.index.nodes:
                continue
            work = WORK_TIME["Clear"]
            method = Method(
                label=label,
                agent=self.name,
                outcomes=(
                    Outcome(
                        label="default",
                        density=1.0,
                        quality=taems.Distribution.point(10.0),
                        duration=taems.Distribution.point(work),
                        cost=taems.Distribution.point(2.0),
                    ),
                ),
            )
            structure = add_node(structure, method, parent="Clear-Roads")
            self.log.info("discovered a blockade: new task", task=label, at=seen.position)
            changed = True
        self.planner.structure = structure
        return changed

    def estimate_durations(self) -> None:
        """Each local method not yet run takes travel time from here plus work time."""
        structure = self.planner.structure
        ran = {d.method for d in self.done}
        for node in structure.nodes:
            if not isinstance(node, Method) or node.is_nonlocal or node.label in ran:
                continue
            if node.agent != self.name or len(node.outcomes) != 1:
                continue
            estimate = self.estimate(node.label)
            if estimate is not None:
                structure = update_outcome(
                    structure,
                    node.label,
                    node.outcomes[0].label,
                    duration=taems.Distribution.point(round(estimate, 1)),
                )
        self.planner.structure = structure

    def estimate(self, method: str) -> float | None:
        """Seconds ``method`` should take from here, or None to keep the model's."""
        target = self.destination(method)
        if target is None:
            return None
        return self.travel_time(target) + WORK_TIME[method.partition("-")[0]]

    async def plan(self) -> None:
        """Re-estimate durations and schedule again."""
        self.estimate_durations()
        structure = self.planner.structure
        plan = await self.planner.replan()
        self.plans.append((structure, plan))
        self.planned.set()
        methods = [e.method for e in plan.elements] if plan is not None else []
        self.log.info("planned", methods=methods, quality=plan.quality if plan else 0.0)

    def next_method(self) -> str | None:
        """The first method of the current plan that has not run yet."""
        plan = self.planner.plan
        ran = {d.method for d in self.done}
        if plan is None:
            return None
        for element in sorted(plan.elements, key=lambda e: e.start):
            node = self.planner.structure.index.methods.get(element.method)
            if element.method not in ran and node is not None and node.agent == self.name:
                return element.method
        return None

    async def execute(self, method: str) -> bool:
        """Carry out ``method`` through the body; True when the world said ok."""
        verb = method.partition("-")[0]
        target = self.destination(method)
        if verb not in _ACTION or target is None:
            if method.startswith("Patrol"):
                await self.work(WORK_TIME["Clear"])
                return True
            self.log.warning("no way to execute", method=method)
            return False
        thing = method.partition("-")[2]
        await self.go(target)
        await self.work(WORK_TIME[verb])
        ok = await self.act(_ACTION[verb], thing)
        if not ok:  # stopped short of it: push up to it and try once more
            await self.go(target)
            ok = await self.act(_ACTION[verb], thing)
        return ok


class Ambulance(RescueAgent):
    """The ambulance: asks for the commitments its pickup needs, then rescues.

    Args:
        taems: As for :class:`RescueAgent`.
        route: Points from the hospital to the civilians (the last point is
            where they are); delivery drives it backwards to the hospital.
        timeout: World seconds a helper has to answer a request.
        tries: How many rounds of requests before giving up.
        speed: As for :class:`RescueAgent`.
        inline_planning: As for :class:`RescueAgent`.
        announce: As for :class:`RescueAgent`.
        sync: As for :class:`RescueAgent`.
    """

    def __init__(
        self,
        name: str,
        *,
        taems: str,
        route: Sequence[Sequence[float]],
        timeout: float = 3.0,
        tries: int = 6,
        speed: float = 60.0,
        inline_planning: bool = False,
        announce: bool = True,
        sync: bool = False,
    ) -> None:
        super().__init__(
            name,
            taems=taems,
            speed=speed,
            inline_planning=inline_planning,
            announce=announce,
            sync=sync,
        )
        self.route = [(float(x), float(y)) for x, y in route]
        self.carrying: list[str] = []
        """The civilians on board."""
        self.requester = _AskUntilAnswered(self, timeout=timeout, tries=tries)

    async def setup(self) -> None:
        """Start as a rescue agent, then ask for the enabling commitments."""
        await super().setup()
        self.add_behaviour(self.requester)

    def enablers(self) -> dict[str, str]:
        """The objects in the way of each enabled method: ``{object: nonlocal method}``."""
        index = self.planner.structure.index
        out: dict[str, str] = {}
        for node in self.planner.structure.nodes:
            if isinstance(node, Method) and node.is_nonlocal:
                thing = node.label.partition("-")[2]
                if any(nle.kind == "enables" for nle in index.out_of.get(node.label, ())):
                    out[thing] = node.label
        return out

    def estimate(self, method: str) -> float | None:
        """Pickup and delivery drive the route; the rest as for :class:`RescueAgent`."""
        if method.startswith(("Pickup", "Deliver")):
            latest = self.body.latest
            here = latest.position if latest is not None else self.route[0]
            hospital = DISPATCH["Hospital"]
            start = here if method.startswith("Pickup") else self.route[-1]
            points = (
                [start, *self.route]
                if method.startswith("Pickup")
                else [start, *reversed(self.route), hospital]
            )
            length = sum(math.dist(a, b) for a, b in zip(points, points[1:], strict=False))
            return length / self.speed + WORK_TIME[method.partition("-")[0]]
        return super().estimate(method)

    async def execute(self, method: str) -> bool:
        """Drive the route in (waiting for every enabler) and pick up, or deliver."""
        if method.startswith("Pickup"):
            return await self._pick_up()
        if method.startswith("Deliver"):
            return await self._deliver()
        return await super().execute(method)

    async def _pick_up(self) -> bool:
        blockers = self.enablers()
        for point in self.route:
            percept = await self.go(point)
            waiting = [o.name for o in percept.objects if o.name in blockers]
            if waiting:
                self.log.info(
                    "waiting for the enabling work",
                    objects=waiting,
                    methods=[blockers[n] for n in waiting],
                )
                await self.body.wait_for(lambda p: not any(o.name in blockers for o in p.objects))
                self.log.info("the way is clear", objects=waiting)
                await self.go(point)
        await self.work(WORK_TIME["Pickup"])
        seen = self.body.latest.objects if self.body.latest is not None else ()
        civilians = [o.name for o in seen if o.kind == "civilian"]
        results = [await self._pick_up_one(name) for name in civilians]
        self.carrying = [n for n, ok in zip(civilians, results, strict=True) if ok]
        return bool(civilians) and all(results)

    async def _pick_up_one(self, name: str) -> bool:
        if await self.act("pick_up", name):
            return True
        where = self.site(name)
        if where is None:
            return False
        await self.go(where)  # stopped short of it: drive up to it and try again
        return await self.act("pick_up", name)

    async def _deliver(self) -> bool:
        for point in [*reversed(self.route[:-1]), DISPATCH["Hospital"]]:
            await self.go(point)
        await self.work(WORK_TIME["Deliver"])
        results = [await self.act("drop", name) for name in list(self.carrying)]
        return bool(results) and all(results)


class _Execute(OneShotBehaviour):
    """Plan, then run the plan's methods one at a time; re-plan on discoveries."""

    def __init__(self, owner: RescueAgent) -> None:
        super().__init__(name="execute-plan")
        self._owner = owner

    async def run(self) -> None:
        owner = self._owner
        first = await owner.body.wait_for(lambda p: True)
        owner.discover(first)
        await owner.plan()
        while True:
            method = owner.next_method()
            if method is None:
                percept = await owner.next_percept()
                if owner.discover(percept):
                    await owner.plan()
                continue
            start = (owner.body.latest or first).time
            owner.log.info("executing", method=method)
            owner.running = (method, start)
            ok = await owner.execute(method)
            owner.running = None
            finish = (owner.body.latest or first).time
            owner.done.append(Done(owner.name, method, start, finish, ok))
            owner.log.info(
                "executed", method=method, ok=ok, start=round(start, 2), finish=round(finish, 2)
            )
            node = owner.planner.structure.index.methods.get(method)
            if node is not None and len(node.outcomes) == 1:  # learn the observed duration
                owner.planner.structure = learn_outcome(
                    owner.planner.structure, method, duration=[round(finish - start, 2)]
                )
            latest = owner.body.latest
            if latest is not None and owner.discover(latest):
                await owner.plan()


class _AskUntilAnswered(HelpRequester):
    """Asks for the enabling commitments; moves into comm range and retries on silence."""

    def __init__(self, owner: Ambulance, *, timeout: float, tries: int) -> None:
        super().__init__(owner.planner, timeout=timeout, name="ask-for-help", jointly=True)
        self._owner = owner
        self._tries = tries

    async def run(self) -> None:
        owner = self._owner
        await owner.planned.wait()  # durations estimated from where the ambulance is
        for attempt in range(1, self._tries + 1):
            before = len(self.exchanges)
            owner.log.info("asking for the enabling commitments", attempt=attempt)
            await super().run()
            for exchange in self.exchanges[before:]:
                agreed = exchange.agreed
                owner.log.info(
                    "coordination",
                    helper=exchange.request.to_agent,
                    task=exchange.request.task,
                    verdict=exchange.verdict.name if exchange.verdict else "no answer",
                    deadline=agreed.deadline if agreed else None,
                )
            silent = [
                e.request.to_agent
                for e in self.exchanges[before:]
                if e.agreed is None and e.verdict is not Verdict.REJECT
            ]
            if not silent:
                return
            point = owner.route[0]
            owner.log.info(
                "no answer (out of comm range?): moving into comm range and asking again",
                helpers=silent,
                attempt=attempt,
                toward=point,
            )
            if owner.next_method() is None:  # not moving yet: drive towards the incident
                await owner.go(point)
        owner.log.warning("giving up asking", tries=self._tries)

    async def ready(self, helper: str) -> None:
        """Wait until ``helper`` is in the white pages (it may start after us)."""
        self.agent.log.debug("waiting until the helper is live", helper=helper)
        async with await self.agent.ams.subscribe() as events:
            if await self.agent.ams.search(aid=helper):
                return
            async for event in events:
                if event.kind is AMSEventKind.JOINED and event.entry.aid.name == helper:
                    return


def _say(line: str) -> None:
    """Print ``line`` in one write: agents' processes share boot's stdout, and
    ``print`` under ``PYTHONUNBUFFERED`` writes the newline separately, so another
    process's line could land in between."""
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


async def _thread(work: Callable[[], T]) -> T:
    return await asyncio.to_thread(work)


DEFAULT_SCENARIO = HERE / "rescue.world.toml"


@dataclass(frozen=True, slots=True)
class RescueConfig:
    """A single-process run of Robot Rescue.

    Attributes:
        scenario: The world scenario file.
        render: Write an animated GIF of the run here (None: do not render).
        seed: Overrides the scenario's seed.
    """

    scenario: Path = DEFAULT_SCENARIO
    render: Path | None = None
    seed: int | None = None


def team() -> list[RescueAgent]:
    """The team of ``rescue.toml`` for one process: planning inline, no announcing."""
    police = ["blockade"]
    return [
        RescueAgent(
            "Police-A",
            taems="rescue-police-a.ttaems",
            discovers=police,
            inline_planning=True,
            announce=False,
        ),
        RescueAgent(
            "Police-B",
            taems="rescue-police-b.ttaems",
            discovers=police,
            inline_planning=True,
            announce=False,
        ),
        RescueAgent(
            "Fire-Brigade", taems="rescue-fire.ttaems", inline_planning=True, announce=False
        ),
        Ambulance(
            "Ambulance",
            taems="rescue-ambulance.ttaems",
            route=ROUTE,
            inline_planning=True,
            announce=False,
        ),
    ]


ROUTE = ((330.0, 200.0), (590.0, 200.0), (630.0, 200.0))
"""The ambulance's way from the hospital to building 1 (through road B)."""


async def run(config: RescueConfig) -> tuple[bool, list[RescueAgent], list[str]]:
    """Run the rescue in one container on a virtual clock.

    Returns:
        Whether the goal was met, the agents (with what they did), and the
        summary lines.
    """
    from agentrt.clock import VirtualClock
    from agentrt.container import Container
    from world.local import LocalWorld
    from world.scenario import load_scenario
    from world.server import RunOptions

    scenario = load_scenario(config.scenario)
    world = LocalWorld(
        scenario,
        scenario_text=config.scenario.read_text(encoding="utf-8"),
        options=RunOptions(render=config.render, seed=config.seed),
    )
    agents = team()
    async with Container(platform="rescue", clock=VirtualClock(autojump=True)) as container:
        for agent in agents:
            await container.start(agent)
        await container.start(world)
        summary = await world.wait_summary()
        for agent in agents:  # each ends once it has taken in the final percept
            await agent.wait_deleted()
        lines = [
            *summary.lines(),
            "rescue: (one process: messages go directly, not by radio; "
            "agentrt boot routes them within comm range)",
        ]
        for agent in agents:
            lines += agent.report()
    return summary.goal_met, agents, lines


def main(config: RescueConfig) -> int:
    """Run the rescue in one process, print the summary; 0 when every civilian is safe."""
    goal, _, lines = asyncio.run(run(config))
    for line in lines:
        print(line)
    return 0 if goal else 1


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", type=Path, default=DEFAULT_SCENARIO)
    parser.add_argument("--render", type=Path, default=None, metavar="OUT.gif")
    parser.add_argument("--seed", type=int, default=None)
    args = parser.parse_args()
    raise SystemExit(main(RescueConfig(args.scenario, args.render, args.seed)))
