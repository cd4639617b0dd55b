# mypy: disallow-untyped-calls=False
# (zenoh-python 1.10's stubs leave Session.close() unannotated.)
"""The platform tools behind ``agentrt ps``, ``df``, ``send``, ``sniff`` and ``router``.

Each joins the platform with its own zenoh session (a peer, or a client of a
router), does its work and closes the session on every path. Output goes to a
``write`` function, one line per item; ``--format json`` gives one JSON object
per line for machines.
"""

from __future__ import annotations

import asyncio
import json
import logging
import os
import time
import uuid
from collections.abc import Callable, Mapping
from datetime import datetime
from typing import Literal

from agentrt.acl import codec
from agentrt.acl._exceptions import ACLDecodeError
from agentrt.acl.aid import AID
from agentrt.acl.message import ACLMessage
from agentrt.acl.performative import Performative
from agentrt.boot.stopping import stop_requested, wait_first
from agentrt.state import AgentState
from agentrt.transport.base import undeliverable
from agentrt.transport.directory import AMSEntry
from agentrt.transport.zenoh_config import ZenohSettings, open_session
from agentrt.transport.zenoh_directory import DirectoryDecodeError, decode_entry
from agentrt.transport.zenoh_link import RawSample, ZenohLink
from agentrt.transport.zenoh_transport import ZenohTransport

__all__ = ["OutputFormat", "Write", "df", "ps", "router", "send", "sniff"]

_log = logging.getLogger(__name__)

OutputFormat = Literal["text", "json"]
Write = Callable[[str], None]
"""Where a tool prints: one call per line."""


async def ps(settings: ZenohSettings, platform: str, write: Write, fmt: OutputFormat) -> int:
    """List the live agents of ``platform`` with state, container and process id."""
    link = await ZenohLink.open(settings, platform)
    try:
        rows: list[tuple[AMSEntry, int | None]] = []
        for reply in await link.query(link.keys.all("ams")):
            try:
                rows.append(decode_entry(reply.payload))
            except DirectoryDecodeError as error:
                _log.warning("ignoring a bad AMS reply from %s: %s", reply.key, error)
        rows.sort(key=lambda row: row[0].aid.name)
        if fmt == "json":
            for entry, pid in rows:
                write(json.dumps(_entry_json(entry, pid)))
        else:
            write(f"{'NAME':<24} {'STATE':<10} {'CONTAINER':<24} PID")
            for entry, pid in rows:
                write(f"{entry.aid.name:<24} {entry.state.value:<10} {entry.container:<24} {pid}")
        return 0
    finally:
        link.close()


def _entry_json(entry: AMSEntry, pid: int | None) -> dict[str, object]:
    return {
        "aid": str(entry.aid),
        "state": entry.state.value,
        "container": entry.container,
        "pid": pid,
    }


async def df(
    settings: ZenohSettings,
    platform: str,
    write: Write,
    fmt: OutputFormat,
    *,
    type: str | None = None,
    properties: Mapping[str, str] | None = None,
) -> int:
    """List the DF registrations of ``platform`` matching ``type`` and ``properties``."""
    transport = ZenohTransport(settings=settings, platform=platform)
    try:
        entries = await transport.df.search(type, properties)
        if fmt == "json":
            for e in entries:
                s = e.service
                write(
                    json.dumps(
                        {
                            "aid": str(e.aid),
                            "type": s.type,
                            "name": s.name,
                            "properties": dict(s.properties),
                        }
                    )
                )
        else:
            write(f"{'AGENT':<24} {'TYPE':<20} {'NAME':<20} PROPERTIES")
            for e in entries:
                props = " ".join(f"{k}={v}" for k, v in sorted(e.service.properties.items()))
                write(f"{e.aid.name:<24} {e.service.type:<20} {e.service.name:<20} {props}")
        return 0
    finally:
        await transport.aclose()


async def send(
    settings: ZenohSettings,
    platform: str,
    write: Write,
    fmt: OutputFormat,
    *,
    to: tuple[str, ...],
    performative: Performative,
    content: str,
    wait_reply: float | None = None,
    wait_live: float | None = None,
) -> int:
    """Send one message from a temporary agent ``cli-<pid>``; optionally wait for a reply.

    With ``wait_live``, first wait up to that many seconds for every receiver to
    be live in the AMS (for scripts that start agents and message them at once).
    Returns 0 when sent (and, with ``wait_reply``, answered), 1 when a receiver
    does not exist or no reply came in time.
    """
    transport = ZenohTransport(settings=settings, platform=platform)
    me = AID(f"cli-{os.getpid()}", platform)
    replies: asyncio.Queue[ACLMessage] = asyncio.Queue()
    try:
        await transport.ams.register(AMSEntry(me, AgentState.ACTIVE, f"agentrt-send-{os.getpid()}"))
        await transport.bind(me, replies.put_nowait)
        if wait_live is not None:
            try:
                async with asyncio.timeout(wait_live):
                    await transport.ams.wait_live(set(to))
            except TimeoutError:
                write(f"not live within {wait_live} s: {', '.join(sorted(to))}")
                return 1
        tag = uuid.uuid4().hex
        msg = ACLMessage(
            performative,
            sender=me,
            receivers=tuple(AID(name, platform) for name in to),
            content=content,
            conversation_id=f"cli-{tag}",
            reply_with=f"cli-{tag}",
        )
        missing = await transport.send(msg)
        for receiver in missing:
            write(_line(undeliverable(msg, receiver), "local", fmt))
        if missing or wait_reply is None:
            return 1 if missing else 0
        try:
            async with asyncio.timeout(wait_reply):
                reply = await replies.get()
        except TimeoutError:
            write(f"no reply within {wait_reply} s")
            return 1
        write(_line(reply, "inbox", fmt))
        return 0
    finally:
        await transport.aclose()


async def sniff(
    settings: ZenohSettings,
    platform: str,
    write: Write,
    fmt: OutputFormat,
    *,
    count: int | None = None,
    ready: Callable[[], None] = lambda: None,
) -> int:
    """Print every ACL message on ``platform`` as it passes, until stopped or ``count`` seen.

    Watches every inbox and every outbox key; an undecodable payload is printed
    as such (with the reason) rather than dropped silently. ``ready`` is called
    once the subscriptions are known to every live agent's process: after they
    are declared, an AMS query goes out on the same links, and each container
    answers it only after it has handled the declarations that came first.
    """
    stop = stop_requested()
    link = await ZenohLink.open(settings, platform)
    try:
        seen = 0
        enough = asyncio.Event()

        def show(sample: RawSample) -> None:
            nonlocal seen
            if count is not None and seen >= count:
                return
            seen += 1
            kind = ":".join(sample.key.split("/")[2:4])
            try:
                write(_line(codec.loads(sample.payload), kind, fmt))
            except ACLDecodeError as error:
                write(_garbage(sample, error, fmt))
            if count is not None and seen >= count:
                enough.set()

        for kind in ("inbox", "outbox"):
            link.subscribe(link.keys.all(kind)).set_handler(show)
        await link.query(link.keys.all("ams"))
        ready()
        await wait_first(stop.wait(), enough.wait())
        return 0
    finally:
        link.close()


def _line(msg: ACLMessage, kind: str, fmt: OutputFormat) -> str:
    stamp = datetime.now().strftime("%H:%M:%S.%f")[:-3]
    if fmt == "json":
        return json.dumps(
            {"time": time.time(), "via": kind, "message": json.loads(codec.dumps(msg))}
        )
    receivers = ",".join(r.name for r in msg.receivers)
    sender = msg.sender.name if msg.sender is not None else "?"
    content = msg.content if isinstance(msg.content, str) else repr(msg.content)
    if content is not None and len(content) > 60:
        content = content[:57] + "..."
    conv = f" [{msg.conversation_id}]" if msg.conversation_id else ""
    return f"{stamp} {kind:<16} {sender} -> {receivers} {msg.performative.value}{conv} {content}"


def _garbage(sample: RawSample, error: ACLDecodeError, fmt: OutputFormat) -> str:
    if fmt == "json":
        return json.dumps({"time": time.time(), "key": sample.key, "error": str(error)})
    return f"{datetime.now().strftime('%H:%M:%S.%f')[:-3]} garbage on {sample.key}: {error}"


async def router(settings: ZenohSettings, write: Write, *, exit_with_parent: bool = False) -> int:
    """Run a zenoh router (zenoh's own router mode) until SIGINT or SIGTERM.

    With ``exit_with_parent`` (a router started by ``agentrt boot``) it also stops
    when its stdin reaches EOF, i.e. when boot is gone, even after SIGKILL.
    """
    stop = stop_requested(watch_stdin=exit_with_parent)
    session = await asyncio.to_thread(open_session, settings)
    try:
        endpoints = ", ".join(settings.listen) or "zenoh's default endpoints"
        write(f"zenoh router {session.zid()} listening on {endpoints}")
        await stop.wait()
        return 0
    finally:
        session.close()
