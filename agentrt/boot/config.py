"""The boot file (``agentrt boot --agents FILE.toml``), validated with pydantic.

A boot file names a platform, the agents to start and, optionally, a world::

    [platform]
    name = "demo"
    listen = ["tcp/127.0.0.1:7447"]   # where this boot's zenoh endpoint listens
    connect = []                       # endpoints of other machines or routers
    topology = "router"                # or "mesh" (see PlatformSpec)

    [world]                            # optional: run agents behind a world process
    scenario = "demo.world.toml"       # relative to this file (then no shared
                                       # ``process`` and no ``connect``: see below)

    [[agents]]
    name = "echo"
    class = "mymodule:EchoAgent"       # importable; this file's folder is on sys.path
    args = { greeting = "hi" }         # keyword arguments for the constructor
    process = "group-1"                # optional: agents naming one process share it
    restart = "on-failure"             # "never" (default) or "on-failure"
    max_restarts = 3                   # on-failure: give up after this many restarts

With a ``[world]`` table each agent is its own zenoh user behind the run's
router (:mod:`agentrt.boot.radio`), so agents cannot share a process, and the
router is boot's own (``platform.connect`` and ``mode`` are refused).

Every error names the file, the key (``agents[1].class``) and what was expected.
"""

from __future__ import annotations

import re
import tomllib
from collections import Counter
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Literal, final

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    JsonValue,
    ValidationError,
    field_validator,
    model_validator,
)

from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_keys import InvalidNameError, validate_name

__all__ = [
    "AgentSpec",
    "BootConfig",
    "BootConfigError",
    "PlatformSpec",
    "RestartPolicy",
    "Topology",
    "WorldSpec",
    "load_boot_config",
]


class BootConfigError(ValueError):
    """A boot file that cannot be read or does not validate; the message names file and key."""


class RestartPolicy(StrEnum):
    """When the supervisor restarts an agent's process after it ended."""

    NEVER = "never"
    ON_FAILURE = "on-failure"


def _chunk(value: str) -> str:
    try:
        return validate_name(value)
    except InvalidNameError as error:
        raise ValueError(str(error)) from None


class _Model(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)


Topology = Literal["router", "mesh"]
"""How boot's own processes are connected (``[platform] topology``).

``router`` (default): boot's process is the zenoh router of the run and its
agent processes are clients of it: N links for N processes, each agent process
opens one connection and needs no listening port. ``mesh``: boot and its agents
are zenoh peers that learn each other through boot (gossip) and link directly:
one hop less per message, but N(N-1)/2 links to set up (about 1,225 for 50).
"""


@final
class PlatformSpec(_Model):
    """The ``[platform]`` table: the platform name and this boot's zenoh endpoints.

    Invariant: ``mode`` (boot's own zenoh mode) matters only with ``topology =
    "mesh"``; with ``"router"`` boot is a zenoh router, so ``mode`` must stay ``peer``.
    """

    name: str
    mode: Literal["peer", "client"] = "peer"
    topology: Topology = "router"
    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    multicast_scouting: bool = False
    launcher: bool = True
    """Fork agent processes from a pre-imported launcher (:mod:`agentrt.boot.launcher`);
    ``false`` starts a fresh interpreter for each (slower to boot, nothing shared)."""

    @field_validator("name")
    @classmethod
    def _name(cls, value: str) -> str:
        return _chunk(value)

    @field_validator("listen", "connect")
    @classmethod
    def _endpoints(cls, value: tuple[str, ...]) -> tuple[str, ...]:
        for endpoint in value:
            if "/" not in endpoint:
                raise ValueError(
                    f"endpoint {endpoint!r}: expected PROTOCOL/ADDRESS like tcp/127.0.0.1:7447"
                )
        return value

    @model_validator(mode="after")
    def _router_mode(self) -> PlatformSpec:
        if self.topology == "router" and self.mode != "peer":
            raise ValueError(
                f'mode {self.mode!r} needs topology = "mesh" '
                '(with the default topology "router", boot itself is the zenoh router)'
            )
        return self

    def settings(self) -> ZenohSettings:
        """The zenoh settings of the boot process itself."""
        return ZenohSettings(
            mode="router" if self.topology == "router" else self.mode,
            listen=self.listen,
            connect=self.connect,
            multicast_scouting=self.multicast_scouting,
        )


@final
class AgentSpec(_Model):
    """One ``[[agents]]`` entry."""

    name: str
    class_path: Annotated[str, Field(alias="class")]
    args: dict[str, JsonValue] = {}
    process: str | None = None
    restart: RestartPolicy = RestartPolicy.NEVER
    max_restarts: Annotated[int, Field(ge=0)] = 3

    @field_validator("name", "process")
    @classmethod
    def _name(cls, value: str | None) -> str | None:
        return None if value is None else _chunk(value)

    @field_validator("class_path")
    @classmethod
    def _class_path(cls, value: str) -> str:
        if re.fullmatch(r"[A-Za-z_][\w.]*:[A-Za-z_][\w.]*", value) is None:
            raise ValueError(f"expected MODULE:CLASS like 'mymodule:EchoAgent', got {value!r}")
        return value


@final
class WorldSpec(_Model):
    """The optional ``[world]`` table; its keys become ``agentrt world`` options."""

    scenario: Path
    speed: Annotated[float, Field(gt=0)] | None = None
    seed: int | None = None
    render: Path | None = None

    def command_options(self) -> list[str]:
        """``--scenario PATH [--speed X] [--seed N] [--render OUT]`` for ``agentrt world``."""
        options = ["--scenario", str(self.scenario)]
        for key in ("speed", "seed", "render"):
            value = getattr(self, key)
            if value is not None:
                options += [f"--{key}", str(value)]
        return options


@final
class BootConfig(_Model):
    """A whole boot file. Invariant: agent names are unique; paths are absolute."""

    platform: PlatformSpec
    agents: tuple[AgentSpec, ...]
    world: WorldSpec | None = None
    source: Path = Path("<memory>")

    @field_validator("agents")
    @classmethod
    def _unique(cls, agents: tuple[AgentSpec, ...]) -> tuple[AgentSpec, ...]:
        duplicates = sorted(n for n, c in Counter(a.name for a in agents).items() if c > 1)
        if duplicates:
            raise ValueError(f"agent names must be unique; repeated: {', '.join(duplicates)}")
        if not agents:
            raise ValueError("at least one [[agents]] entry is needed")
        return agents

    @model_validator(mode="after")
    def _radio(self) -> BootConfig:
        """A world run gives each agent its own zenoh user, so its own process."""
        if self.world is None:
            return self
        shared = [a.name for a in self.agents if a.process is not None]
        if shared:
            raise ValueError(
                "with a [world] table every agent runs in its own process as its own "
                f"zenoh user; remove 'process' from: {', '.join(shared)}"
            )
        if self.platform.connect or self.platform.mode != "peer":
            raise ValueError(
                "with a [world] table boot runs the platform's router itself; "
                "platform.connect and platform.mode are not supported"
            )
        return self

    @property
    def folder(self) -> Path:
        """The boot file's folder: put on ``sys.path`` and the base of relative paths."""
        return self.source.parent

    def process_groups(self) -> dict[str, tuple[AgentSpec, ...]]:
        """Agents by OS process: a named ``process`` groups; otherwise one per agent.

        Invariant: order follows the file; the group key of an ungrouped agent is its name.
        """
        groups: dict[str, list[AgentSpec]] = {}
        for agent in self.agents:
            groups.setdefault(agent.process or agent.name, []).append(agent)
        return {key: tuple(members) for key, members in groups.items()}


def load_boot_config(path: Path) -> BootConfig:
    """Read and validate the boot file at ``path``.

    Raises:
        BootConfigError: unreadable file, TOML syntax error (with line and column)
            or a validation error, one ``FILE: KEY: reason`` line per problem.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as error:
        raise BootConfigError(f"{path}: cannot read: {error.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise BootConfigError(f"{path}: invalid TOML: {error}") from None
    try:
        config = BootConfig.model_validate({**data, "source": path.resolve()})
    except ValidationError as error:
        lines = [f"{path}: {_location(e['loc'], data)}: {e['msg']}" for e in error.errors()]
        raise BootConfigError("\n".join(lines)) from None
    if config.world is not None and not config.world.scenario.is_absolute():
        world = config.world.model_copy(update={"scenario": config.folder / config.world.scenario})
        config = config.model_copy(update={"world": world})
    return config


def _location(loc: tuple[int | str, ...], data: object) -> str:
    text = ""
    for part in loc:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if text else "") + ("class" if part == "class_path" else part)
    return text or "(top level)"
