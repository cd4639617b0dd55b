"""Scenario files: the arena, obstacles, objects, forces, bodies and goal of a world.

A scenario is a TOML file validated into frozen pydantic models. Every error names
the file, the dotted key and what was expected (:class:`ScenarioError`), so a typo in
``agents[1].radius`` is reported as such rather than as a stack trace.

Units: metres (one world unit), seconds, kilograms, newtons. The y axis points up.

Example::

    [world]
    dt = 0.02
    seed = 7

    [arena]
    width = 800
    height = 400

    [[objects]]
    name = "destination"
    kind = "marker"
    position = [400, 200]

    [[agents]]
    name = "commAgent"
    position = [60, 200]
    sensor_radius = 80
    comm_radius = 1000
"""

from __future__ import annotations

import tomllib
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from world._exceptions import ScenarioError

__all__ = [
    "ActionEffect",
    "ActionSpec",
    "AgentSpec",
    "ArenaSpec",
    "CommsSpec",
    "ForcesSpec",
    "GoalSpec",
    "ObjectSpec",
    "ObstacleSpec",
    "Scenario",
    "WorldSpec",
    "load_scenario",
    "parse_scenario",
]

Vec = tuple[float, float]
Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class WorldSpec(_Model):
    """How the world steps.

    Attributes:
        dt: Fixed physics step in seconds; the world never varies it.
        seed: Seed of the world's one RNG (message loss); same seed and inputs give
            the same run.
        sensor_rate: Default perception rate in Hz for bodies that do not set one.
        max_time: Simulated seconds after which the run ends even if the goal is unmet.
    """

    dt: Positive = 1 / 60
    seed: int = 0
    sensor_rate: Positive = 20.0
    max_time: Positive = 120.0


class ArenaSpec(_Model):
    """A rectangle from (0, 0) to (width, height), walled when ``walls`` is true."""

    width: Positive = 800.0
    height: Positive = 600.0
    walls: bool = True


class ObstacleSpec(_Model):
    """A static solid obstacle: a box (``size``) or a circle (``radius``)."""

    name: str
    shape: Literal["box", "circle"] = "box"
    position: Vec
    size: tuple[Positive, Positive] = (20.0, 20.0)
    radius: Positive = 10.0


class ObjectSpec(_Model):
    """A static object: a marker, something to pick up or rescue, a resource.

    Objects are static sensor shapes unless ``solid`` is true: agents pass over
    them and sense them, which is what markers and pick-ups need.
    """

    name: str
    kind: str = "marker"
    position: Vec
    radius: Positive = 8.0
    solid: bool = False
    colour: str = "#ffd23c"


class ForcesSpec(_Model):
    """Environmental forces.

    Attributes:
        gravity: Acceleration applied to every body (m/s²).
        current: A uniform current velocity (m/s) that drags bodies with ``drag``.
        tide_amplitude: Added to ``current`` times ``sin(2πt / tide_period)``.
        tide_period: Period of the tide in seconds.
        drag: Drag coefficient (1/s) pulling a body's velocity towards the current.
    """

    gravity: Vec = (0.0, 0.0)
    current: Vec = (0.0, 0.0)
    tide_amplitude: Vec = (0.0, 0.0)
    tide_period: Positive = 60.0
    drag: NonNegative = 0.0


class CommsSpec(_Model):
    """The radio model the world applies to messages between embodied agents.

    Attributes:
        loss: Probability in [0, 1] that an in-range message is lost.
        latency: Simulated seconds between send and delivery.
    """

    loss: Annotated[float, Field(ge=0, le=1)] = 0.0
    latency: NonNegative = 0.0


class AgentSpec(_Model):
    """An agent's body: a circle with mass, speed and force limits, sensor and radio.

    Attributes:
        sensor_shape: Also attach a pymunk sensor shape of ``sensor_radius``; it
            reports contacts with objects as percept events and never collides.
    """

    name: str
    position: Vec
    angle: float = 0.0
    radius: Positive = 10.0
    mass: Positive = 1.0
    max_speed: Positive = 50.0
    max_force: Positive = 200.0
    sensor_radius: NonNegative = 100.0
    comm_radius: NonNegative = 200.0
    sensor_rate: Positive | None = None
    sensor_shape: bool = False
    colour: str = "#3ca0ff"


class ActionEffect(StrEnum):
    """What a scenario action does to its target object."""

    REMOVE = "remove"
    """The object leaves the world (cleared, extinguished, rescued, mined)."""
    CARRY = "carry"
    """The object is carried by the agent until dropped."""
    DROP = "drop"
    """The carried object is put down at the agent's position."""


class ActionSpec(_Model):
    """A scenario-defined action, e.g. ``pick_up`` on objects of kind ``victim``.

    Attributes:
        reach: The target must be within this distance of the body's surface.
    """

    name: str
    kinds: tuple[str, ...]
    effect: ActionEffect
    reach: NonNegative = 5.0


class GoalSpec(_Model):
    """The run's goal: every agent in ``agents`` within ``tolerance`` of ``at``, and
    every object in ``objects`` put down (not carried) within ``tolerance`` of ``at``.

    ``objects`` is how a delivery is stated (civilians at a refuge); at least one of
    ``agents`` and ``objects`` is non-empty.
    """

    agents: tuple[str, ...] = ()
    objects: tuple[str, ...] = ()
    at: str
    tolerance: Positive = 25.0


class Scenario(_Model):
    """A whole scenario; names are unique and every reference resolves."""

    world: WorldSpec = WorldSpec()
    arena: ArenaSpec = ArenaSpec()
    forces: ForcesSpec = ForcesSpec()
    comms: CommsSpec = CommsSpec()
    obstacles: tuple[ObstacleSpec, ...] = ()
    objects: tuple[ObjectSpec, ...] = ()
    agents: tuple[AgentSpec, ...] = ()
    actions: tuple[ActionSpec, ...] = ()
    goal: GoalSpec | None = None

    @model_validator(mode="after")
    def _check_references(self) -> Scenario:
        for group, names in (
            ("agents", [a.name for a in self.agents]),
            ("objects", [o.name for o in self.objects]),
            ("actions", [a.name for a in self.actions]),
        ):
            seen: set[str] = set()
            for i, name in enumerate(names):
                if name in seen:
                    raise ValueError(f"{group}[{i}].name: duplicate name {name!r}")
                seen.add(name)
        if self.goal is not None:
            agent_names = {a.name for a in self.agents}
            for name in self.goal.agents:
                if name not in agent_names:
                    raise ValueError(f"goal.agents: unknown agent {name!r}")
            object_names = {o.name for o in self.objects}
            if self.goal.at not in object_names:
                raise ValueError(f"goal.at: unknown object {self.goal.at!r}")
            for name in self.goal.objects:
                if name not in object_names:
                    raise ValueError(f"goal.objects: unknown object {name!r}")
            if not self.goal.agents and not self.goal.objects:
                raise ValueError("goal: expected agents or objects (or both)")
        return self

    def agent(self, name: str) -> AgentSpec:
        """Return the body of agent ``name``; raises KeyError when there is none."""
        for spec in self.agents:
            if spec.name == name:
                return spec
        raise KeyError(name)


def parse_scenario(text: str, *, path: str = "<string>") -> Scenario:
    """Parse scenario TOML ``text``; ``path`` names it in errors.

    Raises:
        ScenarioError: the text is not TOML or does not match the schema.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(path, "<toml>", str(exc)) from exc
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        error = exc.errors()[0]
        key = _dotted(error["loc"])
        message = error["msg"]
        if message.startswith("Value error, "):
            message = message.removeprefix("Value error, ")
            if ": " in message:
                key, message = message.split(": ", 1)
        raise ScenarioError(path, key or "<root>", message) from exc


def load_scenario(path: Path | str) -> Scenario:
    """Read and validate the scenario file at ``path``.

    Raises:
        ScenarioError: the file is missing, not TOML, or does not match the schema.
    """
    file = Path(path)
    try:
        text = file.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(str(file), "<file>", f"cannot read: {exc.strerror}") from exc
    return parse_scenario(text, path=str(file))


def _dotted(loc: tuple[int | str, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else part
    return out
