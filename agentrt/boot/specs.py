"""Pieces shared by the command lines boot builds for its children.

Endpoints as a local child reaches them, the ``--agents`` JSON of an agent
process, and the restart policy of a process that hosts several agents.
"""

from __future__ import annotations

import json
import socket
from collections.abc import Sequence

from agentrt.boot.config import AgentSpec, RestartPolicy

__all__ = ["agents_json", "free_port", "reachable", "restart_policy", "same_host"]

_ANY_HOSTS = ("0.0.0.0", "[::]")


def agents_json(agents: Sequence[AgentSpec]) -> str:
    """The ``--agents`` argument of an agent process: ``[{name, class, args}, ...]``."""
    return json.dumps([{"name": a.name, "class": a.class_path, "args": a.args} for a in agents])


def restart_policy(agents: Sequence[AgentSpec]) -> tuple[RestartPolicy, int]:
    """A shared process restarts on failure if any of its agents asks, up to the smallest limit."""
    asking = [a.max_restarts for a in agents if a.restart is RestartPolicy.ON_FAILURE]
    if not asking:
        return RestartPolicy.NEVER, 0
    return RestartPolicy.ON_FAILURE, min(asking)


def reachable(endpoint: str) -> str:
    """``endpoint`` as a local child connects to it (a wildcard host becomes loopback)."""
    proto, _, address = endpoint.partition("/")
    host, _, port = address.rpartition(":")
    return f"{proto}/127.0.0.1:{port}" if host in _ANY_HOSTS else endpoint


def same_host(endpoint: str) -> str:
    """A listen endpoint on ``endpoint``'s host with a port chosen by the OS."""
    proto, _, address = endpoint.partition("/")
    host, _, _ = address.rpartition(":")
    return f"{proto}/{host}:0"


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])
