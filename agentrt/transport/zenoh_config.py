"""Zenoh session settings for agentrt, in one place.

Every agentrt process (agent container, boot, router, CLI tool, world) opens
its zenoh session from a :class:`ZenohSettings`, so mode, endpoints, scouting and
credentials are decided here and nowhere else.

Why these defaults: multicast scouting is off unless asked for, because tests and
most deployments name their endpoints; gossip scouting stays on, because peers that
connect to one listener learn each other's locators through it and then talk
directly (a full peer mesh, no broker).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, final

import zenoh

__all__ = ["Mode", "ZenohSettings", "open_session"]

Mode = Literal["peer", "client", "router"]
"""Zenoh's session modes: a client needs a router; peers connect to each other."""

_MODES: frozenset[str] = frozenset({"peer", "client", "router"})


@final
@dataclass(frozen=True, slots=True)
class ZenohSettings:
    """How one process joins the zenoh network.

    Attributes:
        mode: ``peer`` (default), ``client`` (through a router) or ``router``.
        listen: endpoints this session listens on, e.g. ``tcp/127.0.0.1:7447``.
            Empty means zenoh's default (a peer listens on every interface, a
            client listens nowhere).
        connect: endpoints of other peers or routers to connect to.
        multicast_scouting: discover peers by UDP multicast (off by default).
        multicast_interface: restrict multicast scouting to this interface.
        user: usrpwd user name presented to a router with authentication.
        password: usrpwd password (only with ``user``).
        connect_timeout_ms: how long opening waits for a ``connect`` endpoint;
            zenoh reports a refused login only as this timeout.
        config_file: a zenoh JSON5 config file loaded first (e.g. a router's
            ``access_control`` and ``transport/auth`` blocks); the fields above
            are applied on top of it.
    """

    mode: Mode = "peer"
    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    multicast_scouting: bool = False
    multicast_interface: str | None = None
    user: str | None = None
    password: str | None = field(default=None, repr=False)
    connect_timeout_ms: int | None = None
    config_file: Path | None = None

    def __post_init__(self) -> None:
        if self.mode not in _MODES:
            raise ValueError(f"zenoh mode {self.mode!r}: expected one of peer, client, router")
        if (self.user is None) != (self.password is None):
            raise ValueError("zenoh usrpwd: give both user and password, or neither")
        for endpoint in (*self.listen, *self.connect):
            if "/" not in endpoint:
                raise ValueError(
                    f"zenoh endpoint {endpoint!r}: expected PROTOCOL/ADDRESS, "
                    "e.g. tcp/127.0.0.1:7447"
                )
        if self.mode == "client" and not self.connect:
            raise ValueError("zenoh client mode needs at least one connect endpoint (a router)")

    @classmethod
    def from_options(
        cls,
        *,
        mode: Mode = "peer",
        listen: Sequence[str] = (),
        connect: Sequence[str] = (),
        multicast_scouting: bool = False,
        user: str | None = None,
        password: str | None = None,
        config_file: Path | None = None,
    ) -> ZenohSettings:
        """Build settings from lists (command-line or TOML values)."""
        return cls(
            mode=mode,
            listen=tuple(listen),
            connect=tuple(connect),
            multicast_scouting=multicast_scouting,
            user=user,
            password=password,
            config_file=config_file,
        )

    def to_config(self) -> zenoh.Config:
        """The zenoh ``Config`` these settings describe."""
        conf = (
            zenoh.Config()
            if self.config_file is None
            else zenoh.Config.from_file(str(self.config_file))
        )
        conf.insert_json5("mode", json.dumps(self.mode))
        if self.listen:
            conf.insert_json5("listen/endpoints", json.dumps(list(self.listen)))
        if self.connect:
            conf.insert_json5("connect/endpoints", json.dumps(list(self.connect)))
        conf.insert_json5("scouting/multicast/enabled", json.dumps(self.multicast_scouting))
        if self.multicast_interface is not None:
            conf.insert_json5("scouting/multicast/interface", json.dumps(self.multicast_interface))
        if self.user is not None:
            conf.insert_json5("transport/auth/usrpwd/user", json.dumps(self.user))
            conf.insert_json5("transport/auth/usrpwd/password", json.dumps(self.password))
        if self.connect_timeout_ms is not None:
            conf.insert_json5("connect/timeout_ms", json.dumps(self.connect_timeout_ms))
        return conf

    def to_args(self) -> list[str]:
        """These settings as ``agentrt`` command-line options, for child processes.

        The password is never put on a command line (other users can read argv):
        the parent passes it in the ``AGENTRT_ZENOH_PASSWORD`` environment variable.
        """
        args = ["--mode", self.mode]
        for endpoint in self.connect:
            args += ["--connect", endpoint]
        for endpoint in self.listen:
            args += ["--listen", endpoint]
        if self.multicast_scouting:
            args.append("--scouting")
        if self.user is not None:
            args += ["--user", self.user]
        return args


def open_session(settings: ZenohSettings) -> zenoh.Session:
    """Open a zenoh session; the caller owns it and must ``close()`` it on every path.

    A process must not fork after this call (a forked child's own session hangs):
    start other processes with ``subprocess`` or the multiprocessing spawn method.
    """
    return zenoh.open(settings.to_config())
