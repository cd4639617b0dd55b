"""The zenoh key space of an agentrt platform, in one place.

Every key an agentrt process puts, subscribes to, queries or declares is built
here, so the layout below is the only contract between containers, the world
process and zenoh access-control rules. All keys live under the platform prefix
``agentrt/<platform>/``:

============================  ===================================================
``inbox/<agent>``             ACL messages for ``<agent>``. Its container
                              subscribes to its own agents' inboxes only.
``outbox/<agent>``            ACL messages sent by ``<agent>`` when a world runs
                              ("radio" routing): the world subscribes to
                              ``outbox/*`` and relays to ``inbox/<receiver>``
                              only within comm range.
``alive/<agent>``             liveliness token: present while the agent lives.
``ams/<agent>``               queryable: the agent's description (state,
                              container, pid) as JSON.
``df/<agent>``                queryable: the agent's DF registrations as JSON; a
                              put on the same key announces a change.
``world/...``                 reserved for the world process.
============================  ===================================================

Invariant: an agent name or a platform name is exactly one key chunk (see
:func:`validate_name`), so ``inbox/*`` matches one key per agent and an
access-control rule on ``outbox/<agent>`` cannot be widened by a crafted name.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Final, final

__all__ = ["InvalidNameError", "PlatformKeys", "validate_name"]

ROOT: Final = "agentrt"

# Characters zenoh forbids or treats specially inside a chunk, plus whitespace and
# control characters, which are legal for zenoh but never sane in an agent name.
_FORBIDDEN: Final = re.compile(r"[/*$?#\s\x00-\x1f\x7f]")


class InvalidNameError(ValueError):
    """An agent or platform name that is not a single, plain zenoh key chunk."""


def validate_name(name: str, *, what: str = "agent name") -> str:
    """Return ``name`` unchanged if it is one valid key chunk, else raise.

    Args:
        name: the agent or platform name to check.
        what: how the error message refers to the name (e.g. ``"platform name"``).

    Raises:
        InvalidNameError: ``name`` is empty, contains ``/ * $ ? #``, whitespace or
            control characters, or is ``.``/``..``.

    >>> validate_name("robot-1")
    'robot-1'
    """
    if not name:
        raise InvalidNameError(f"invalid {what} {name!r}: must not be empty")
    bad = _FORBIDDEN.search(name)
    if bad is not None:
        raise InvalidNameError(
            f"invalid {what} {name!r}: character {bad.group()!r} is not allowed "
            "(a name is one zenoh key chunk: no '/', '*', '$', '?', '#' or whitespace)"
        )
    if name in (".", ".."):
        raise InvalidNameError(f"invalid {what} {name!r}: '.' and '..' are reserved")
    return name


@final
@dataclass(frozen=True, slots=True)
class PlatformKeys:
    """The keys of one platform; the only place that maps agent names to keys.

    >>> keys = PlatformKeys("demo")
    >>> keys.inbox("echo")
    'agentrt/demo/inbox/echo'
    >>> keys.agent_of(keys.inbox("echo"))
    'echo'
    """

    platform: str

    def __post_init__(self) -> None:
        validate_name(self.platform, what="platform name")

    @property
    def prefix(self) -> str:
        """``agentrt/<platform>``, the prefix of every key of this platform."""
        return f"{ROOT}/{self.platform}"

    def inbox(self, agent: str) -> str:
        """The key an agent's container subscribes to for its incoming messages."""
        return self._key("inbox", agent)

    def outbox(self, agent: str) -> str:
        """The key an embodied agent publishes on when the world relays (radio mode)."""
        return self._key("outbox", agent)

    def alive(self, agent: str) -> str:
        """The liveliness token key that says the agent is live (white pages)."""
        return self._key("alive", agent)

    def ams(self, agent: str) -> str:
        """The queryable key answering with the agent's AMS description."""
        return self._key("ams", agent)

    def df(self, agent: str) -> str:
        """The queryable key answering with the agent's DF registrations."""
        return self._key("df", agent)

    def world(self, *chunks: str) -> str:
        """A key under ``world/``, reserved for the world process."""
        for chunk in chunks:
            validate_name(chunk, what="world key chunk")
        return "/".join((self.prefix, "world", *chunks))

    def all(self, kind: str) -> str:
        """The wildcard key ``agentrt/<p>/<kind>/*`` matching every agent's key of a kind.

        Args:
            kind: one of ``inbox``, ``outbox``, ``alive``, ``ams``, ``df``.
        """
        if kind not in _KINDS:
            raise ValueError(f"unknown key kind {kind!r}; expected one of {sorted(_KINDS)}")
        return f"{self.prefix}/{kind}/*"

    def agent_of(self, key: str) -> str:
        """The agent name in a per-agent key of this platform (the last chunk).

        Raises:
            ValueError: ``key`` is not ``agentrt/<platform>/<kind>/<agent>``.
        """
        parts = str(key).split("/")
        if (
            len(parts) != 4
            or parts[0] != ROOT
            or parts[1] != self.platform
            or parts[2] not in _KINDS
        ):
            raise ValueError(f"key {key!r} is not a per-agent key of platform {self.platform!r}")
        return parts[3]

    def _key(self, kind: str, agent: str) -> str:
        return f"{self.prefix}/{kind}/{validate_name(agent)}"


_KINDS: Final = frozenset({"inbox", "outbox", "alive", "ams", "df"})
