"""Running a platform: boot files, agent processes, the supervisor and the tools.

``agentrt boot`` (:func:`boot`) reads a boot file (:func:`load_boot_config`),
starts each agent group in its own OS process (:func:`run_agents` is what such a
process runs) and supervises them (:class:`Supervisor`). A boot file with a
``[world]`` table runs behind a router that enforces the radio gate
(:func:`radio_plan`, :class:`RadioPlan`). Without one, agent processes are forked
from a pre-imported :class:`Launcher` that never opens zenoh. The tools behind
``agentrt ps``, ``df``, ``send``, ``sniff`` and ``router`` are in
:mod:`agentrt.boot.tools`.

Names are imported on first use, so that an agent process, which needs only
:mod:`agentrt.boot.process`, does not pay for pydantic and the supervisor.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from agentrt.boot.config import (
        AgentSpec,
        BootConfig,
        BootConfigError,
        PlatformSpec,
        RestartPolicy,
        Topology,
        WorldSpec,
        load_boot_config,
    )
    from agentrt.boot.launcher import LaunchedProcess, Launcher
    from agentrt.boot.process import AgentLaunch, AgentLoadError, load_agent_class, run_agents
    from agentrt.boot.radio import RadioPlan, RouterError, radio_plan
    from agentrt.boot.run import boot
    from agentrt.boot.stopping import stop_requested
    from agentrt.boot.supervisor import ProcessSpec, Supervisor

__all__ = [
    "AgentLaunch",
    "AgentLoadError",
    "AgentSpec",
    "BootConfig",
    "BootConfigError",
    "LaunchedProcess",
    "Launcher",
    "PlatformSpec",
    "ProcessSpec",
    "RadioPlan",
    "RestartPolicy",
    "RouterError",
    "Supervisor",
    "Topology",
    "WorldSpec",
    "boot",
    "load_agent_class",
    "load_boot_config",
    "radio_plan",
    "run_agents",
    "stop_requested",
]

_HOME = {
    "AgentSpec": "config",
    "BootConfig": "config",
    "BootConfigError": "config",
    "PlatformSpec": "config",
    "RestartPolicy": "config",
    "Topology": "config",
    "WorldSpec": "config",
    "load_boot_config": "config",
    "LaunchedProcess": "launcher",
    "Launcher": "launcher",
    "AgentLaunch": "process",
    "AgentLoadError": "process",
    "load_agent_class": "process",
    "run_agents": "process",
    "RadioPlan": "radio",
    "RouterError": "radio",
    "radio_plan": "radio",
    "boot": "run",
    "stop_requested": "stopping",
    "ProcessSpec": "supervisor",
    "Supervisor": "supervisor",
}


def __getattr__(name: str) -> object:
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module 'agentrt.boot' has no attribute {name!r}")
    return getattr(import_module(f"agentrt.boot.{home}"), name)
