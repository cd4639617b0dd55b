"""Zenoh credentials and access-control rules that make the radio gate unbypassable.

In radio mode every process is a zenoh *client* of one router (a client never
talks to another client directly), and the router authenticates each client by
usrpwd and applies ACL rules by user name:

* the ``world`` (and any ``admin`` user, such as the boot supervisor) may do
  anything on the platform's keys;
* an agent may put only on its own ``outbox/<self>`` (every message it sends,
  body commands to the world included), ``ams/<self>`` and ``df/<self>``;
  subscribe only to its own ``inbox/<self>`` (relayed messages and its percepts),
  ``world/clock`` and the directories (``ams/*``, ``df/*``); declare its own
  liveliness token and AMS/DF queryables; and receive (egress) puts only on
  those same keys.

So an agent that puts on another agent's inbox, or subscribes to it, is refused
by the router, whatever its code does.

:func:`generate_access` writes one run's files: a usrpwd dictionary with a fresh
random password per user, and the router's JSON5 config. Passwords never appear
on command lines; children get theirs in ``AGENTRT_ZENOH_PASSWORD``.
"""

from __future__ import annotations

import json
import os
import secrets
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Final, final

from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_keys import PlatformKeys, validate_name

__all__ = ["PASSWORD_ENV", "WORLD_USER", "RadioAccess", "generate_access"]

WORLD_USER: Final = "world"
"""The user name (and AMS name) of the world process."""

PASSWORD_ENV: Final = "AGENTRT_ZENOH_PASSWORD"
"""The environment variable a child process reads its zenoh password from."""

_ALL_MESSAGES: Final = (
    "put",
    "delete",
    "declare_subscriber",
    "query",
    "declare_queryable",
    "reply",
    "liveliness_token",
    "declare_liveliness_subscriber",
    "liveliness_query",
)


@final
@dataclass(frozen=True, slots=True)
class RadioAccess:
    """One run's credentials and router config.

    Attributes:
        router_config: The router's JSON5 config file (auth + access control).
        listen: The router's endpoint, which every client connects to.
        passwords: Password of each user (agents, ``world``, admins).
    """

    router_config: Path
    listen: str
    passwords: dict[str, str] = field(repr=False)

    def router_settings(self) -> ZenohSettings:
        """Settings for the router process itself."""
        return ZenohSettings(mode="router", listen=(self.listen,), config_file=self.router_config)

    def client_settings(self, user: str, *, connect_timeout_ms: int | None = None) -> ZenohSettings:
        """Client settings of ``user`` (an agent, ``world`` or an admin).

        Raises:
            KeyError: ``user`` has no credentials in this run.
        """
        return ZenohSettings(
            mode="client",
            connect=(self.listen,),
            listen=("tcp/127.0.0.1:0",),
            user=user,
            password=self.passwords[user],
            connect_timeout_ms=connect_timeout_ms,
        )

    def child_env(self, user: str) -> dict[str, str]:
        """The environment of a child process running as ``user``."""
        return {**os.environ, PASSWORD_ENV: self.passwords[user]}


def generate_access(
    folder: Path,
    platform: str,
    agents: Sequence[str],
    *,
    listen: str,
    admins: Sequence[str] = ("admin",),
) -> RadioAccess:
    """Write fresh credentials and the router's ACL config for one run into ``folder``.

    Args:
        folder: Where to write ``credentials.txt`` and ``router.json5`` (mode 0600).
        platform: The platform whose keys the rules cover.
        agents: The embodied agents' names, one zenoh user each.
        listen: The router's endpoint, e.g. ``tcp/127.0.0.1:7447``.
        admins: Extra users with full access besides ``world`` (the boot supervisor).
    """
    keys = PlatformKeys(platform)
    for agent in agents:
        validate_name(agent)
        if agent == WORLD_USER or agent in admins:
            raise ValueError(f"agent name {agent!r} is reserved for the world or an admin")
    users = [WORLD_USER, *admins, *agents]
    passwords = {user: secrets.token_urlsafe(18) for user in users}
    folder.mkdir(parents=True, exist_ok=True)
    credentials = folder / "credentials.txt"
    _write_private(credentials, "".join(f"{u}:{p}\n" for u, p in passwords.items()))
    rules: list[dict[str, object]] = [
        {
            "id": "full",
            "messages": list(_ALL_MESSAGES),
            "flows": ["ingress", "egress"],
            "permission": "allow",
            "key_exprs": [f"{keys.prefix}/**"],
        }
    ]
    policies: list[dict[str, object]] = [{"rules": ["full"], "subjects": ["trusted"]}]
    subjects: list[dict[str, object]] = [{"id": "trusted", "usernames": [WORLD_USER, *admins]}]
    for agent in agents:
        own = [keys.outbox(agent), keys.ams(agent), keys.df(agent)]
        hear = [keys.inbox(agent), keys.world("clock")]
        directory = [keys.all("ams"), keys.all("df")]
        alive = [keys.alive(agent)]
        agent_rules: list[dict[str, object]] = [
            _rule(f"{agent}-put", ["put", "delete"], ["ingress"], own),
            _rule(f"{agent}-sub", ["declare_subscriber"], ["ingress"], hear + directory),
            _rule(
                f"{agent}-serve",
                ["declare_queryable", "reply"],
                ["ingress"],
                [keys.ams(agent), keys.df(agent)],
            ),  # fmt: skip
            _rule(f"{agent}-ask", ["query"], ["ingress"], directory),
            _rule(f"{agent}-token", ["liveliness_token"], ["ingress"], alive),
            _rule(
                f"{agent}-alive",
                ["declare_liveliness_subscriber", "liveliness_query"],
                ["ingress"],
                [keys.all("alive")],
            ),  # fmt: skip
            _rule(f"{agent}-hear", ["put", "delete"], ["egress"], hear + directory),
            _rule(
                f"{agent}-see",
                [m for m in _ALL_MESSAGES if m not in ("put", "delete")],
                ["egress"],
                [f"{keys.prefix}/**"],
            ),
        ]
        rules.extend(agent_rules)
        subjects.append({"id": f"user-{agent}", "usernames": [agent]})
        policies.append({"rules": [r["id"] for r in agent_rules], "subjects": [f"user-{agent}"]})
    config = {
        "mode": "router",
        "listen": {"endpoints": [listen]},
        # No scouted peers to wait for at open (zenoh's default waits 500 ms).
        "scouting": {"multicast": {"enabled": False}, "gossip": {"enabled": False}, "delay": 0},
        "transport": {"auth": {"usrpwd": {"dictionary_file": str(credentials)}}},
        "access_control": {
            "enabled": True,
            "default_permission": "deny",
            "rules": rules,
            "subjects": subjects,
            "policies": policies,
        },
    }
    router_config = folder / "router.json5"
    _write_private(router_config, json.dumps(config, indent=2))
    return RadioAccess(router_config, listen, passwords)


def _rule(
    rule_id: str, messages: list[str], flows: list[str], key_exprs: list[str]
) -> dict[str, object]:
    return {
        "id": rule_id,
        "messages": messages,
        "flows": flows,
        "permission": "allow",
        "key_exprs": key_exprs,
    }


def _write_private(path: Path, text: str) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as file:
        file.write(text)
