"""A pre-imported launcher: agent processes forked from a process that never opened zenoh.

An agent process spends most of its start-up CPU importing Python, asyncio,
zenoh, structlog and agentrt (about 0.2 s each here); 50 of them on two cores
take seconds. ``agentrt boot`` therefore starts one launcher (``python -m
agentrt.boot.launcher``, with :mod:`subprocess`, so no zenoh state is inherited)
that imports :mod:`agentrt.boot.process` once and then forks one child per
agent process on request; each child opens its own zenoh session, so the fork
trap (a child forked *after* a session was opened hangs) cannot occur.

Invariants:
    - The launcher never opens a zenoh session (it imports zenoh and nothing more)
      and stays single-threaded; :func:`serve` checks that before each fork, since
      a zenoh session starts runtime threads.
    - Each child gets what a subprocess-started agent process gets: its own
      session (``setsid``), the requested environment, boot's stdout/stderr, and a
      stdin pipe whose only writer is the launcher, so the child sees EOF (and
      stops by itself) when the launcher is gone, which happens when boot is gone.

Protocol: boot writes one JSON line per request on the launcher's stdin,
``{"id": N, "args": [...], "env": {...} | null}`` (``args`` are the arguments
of ``python -m agentrt.boot.process``); the launcher answers on ``--reply-fd``
with ``{"id": N, "pid": P}`` after each fork and ``{"pid": P, "code": C}`` when
a child ends (``C`` as :attr:`asyncio.subprocess.Process.returncode` gives it:
negative for a signal). At stdin EOF the launcher waits for its children and
exits 0.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import select
import signal
import sys
from collections.abc import Mapping, Sequence
from typing import IO, Final, final

__all__ = ["LaunchedProcess", "Launcher", "LauncherGoneError"]

MODULE: Final = "agentrt.boot.process"
"""The only module the launcher runs; specs that run anything else are exec'd as usual."""


class LauncherGoneError(RuntimeError):
    """The launcher process has exited, so it cannot fork any more children."""


@final
class LaunchedProcess:
    """A child forked by the launcher, as the supervisor sees it.

    It offers the part of :class:`asyncio.subprocess.Process` the supervisor uses:
    ``pid``, ``returncode``, :meth:`wait`, :meth:`send_signal`, :meth:`kill`.
    Signals go straight to the pid from boot (same user); the exit code comes
    from the launcher, which is the child's parent and reaps it.
    """

    def __init__(self, pid: int) -> None:
        """Track the child ``pid``; its end is reported through :meth:`_ended`."""
        self.pid = pid
        self.returncode: int | None = None
        self._done = asyncio.Event()
        self.stdin: None = None

    async def wait(self) -> int:
        """Wait until the child ended; its exit code (negative: killed by that signal)."""
        await self._done.wait()
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, signum: int) -> None:
        """Send ``signum`` to the child (``ProcessLookupError`` once it ended)."""
        if self.returncode is not None:
            raise ProcessLookupError(self.pid)
        os.kill(self.pid, signum)

    def kill(self) -> None:
        """SIGKILL the child."""
        self.send_signal(signal.SIGKILL)

    def _ended(self, code: int) -> None:
        self.returncode = code
        self._done.set()


@final
class Launcher:
    """Boot's handle on one launcher process (see the module docstring).

    Invariant: after :meth:`aclose` the launcher process has exited and every
    child it forked has been reaped.
    """

    def __init__(
        self,
        process: asyncio.subprocess.Process,
        replies: asyncio.StreamReader,
        transport: asyncio.BaseTransport,
    ) -> None:
        """Use :meth:`start`."""
        self._process = process
        self._replies = replies
        self._reply_transport = transport
        self._next_id = 0
        self._pending: dict[int, asyncio.Future[int]] = {}
        self._children: dict[int, LaunchedProcess] = {}
        self._early: dict[int, int] = {}
        self._reader = asyncio.ensure_future(self._read())

    @classmethod
    async def start(cls, *, env: Mapping[str, str] | None = None) -> Launcher:
        """Start a launcher with :func:`asyncio.create_subprocess_exec` (never fork)."""
        read_fd, write_fd = os.pipe()
        try:
            process = await asyncio.create_subprocess_exec(
                sys.executable,
                "-m",
                "agentrt.boot.launcher",
                "--reply-fd",
                str(write_fd),
                stdin=asyncio.subprocess.PIPE,
                pass_fds=(write_fd,),
                env=dict(env) if env is not None else None,
            )
        finally:
            os.close(write_fd)
        loop = asyncio.get_running_loop()
        replies = asyncio.StreamReader()
        transport, _ = await loop.connect_read_pipe(
            lambda: asyncio.StreamReaderProtocol(replies), os.fdopen(read_fd, "rb", buffering=0)
        )
        return cls(process, replies, transport)

    @property
    def pid(self) -> int:
        """The launcher process's pid."""
        return self._process.pid

    @staticmethod
    def handles(argv: Sequence[str]) -> bool:
        """Whether ``argv`` runs an agent process with this interpreter (so it can be forked)."""
        return len(argv) >= 3 and argv[0] == sys.executable and tuple(argv[1:3]) == ("-m", MODULE)

    async def launch(self, argv: Sequence[str], env: Mapping[str, str] | None) -> LaunchedProcess:
        """Fork an agent process running ``argv`` (see :meth:`handles`) with ``env``.

        Raises:
            LauncherGoneError: the launcher is gone.
        """
        if self._reader.done():
            raise LauncherGoneError("the agent launcher exited")
        request_id = self._next_id
        self._next_id += 1
        future: asyncio.Future[int] = asyncio.get_running_loop().create_future()
        self._pending[request_id] = future
        line = json.dumps({"id": request_id, "args": list(argv[3:]), "env": env})
        stdin = self._process.stdin
        assert stdin is not None
        try:
            stdin.write(line.encode() + b"\n")
            await stdin.drain()
        except (ConnectionError, RuntimeError) as error:
            self._pending.pop(request_id, None)
            raise LauncherGoneError(f"the agent launcher exited: {error}") from None
        pid = await future
        child = LaunchedProcess(pid)
        self._children[pid] = child
        if pid in self._early:
            child._ended(self._early.pop(pid))
        elif self._reader.done():  # the launcher went away before reporting its end
            child._ended(-signal.SIGKILL)
        return child

    async def _read(self) -> None:
        while line := await self._replies.readline():
            reply = json.loads(line)
            if "id" in reply:
                self._pending.pop(reply["id"]).set_result(reply["pid"])
            elif (child := self._children.pop(reply["pid"], None)) is not None:
                child._ended(reply["code"])
            else:  # ended before launch() saw its pid
                self._early[reply["pid"]] = reply["code"]
        gone = LauncherGoneError("the agent launcher exited")
        for future in self._pending.values():
            future.set_exception(gone)
        for child in self._children.values():  # orphans: they stop at stdin EOF
            child._ended(-signal.SIGKILL)

    async def aclose(self) -> None:
        """Close the launcher's stdin and wait until it (and so every child) has ended."""
        stdin = self._process.stdin
        if stdin is not None:
            stdin.close()
        await self._process.wait()
        await self._reader
        self._reply_transport.close()


def _run_child(args: Sequence[str], env: Mapping[str, str] | None, stdin_fd: int) -> None:
    """In a freshly forked child: become an agent process; never returns."""
    code = 1
    try:
        os.setsid()
        os.dup2(stdin_fd, 0)
        os.close(stdin_fd)
        if env is not None:
            os.environ.clear()
            os.environ.update(env)
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        from agentrt.boot import process

        code = process.main(args)
    except SystemExit as exit_:
        code = exit_.code if isinstance(exit_.code, int) else 2
    except BaseException as error:  # report and leave; the supervisor sees code 1
        sys.stderr.write(f"agentrt agent: {type(error).__name__}: {error}\n")
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def _single_threaded() -> bool:
    """True while this process has one thread: no zenoh session (whose runtime
    starts threads) has ever been opened, so a fork inherits no network state."""
    return len(os.listdir("/proc/self/task")) == 1


def _fork_child(
    args: Sequence[str],
    env: Mapping[str, str] | None,
    writers: dict[int, int],
    pidfds: dict[int, int],
    reply: IO[str],
) -> int:
    """Fork one agent process; record its stdin writer and pidfd; return its pid."""
    if not _single_threaded():
        raise RuntimeError("the launcher has threads (a zenoh session?); not forking")
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(write_end)
        for fd in [*writers.values(), *pidfds]:
            os.close(fd)
        reply.close()
        _run_child(args, env, read_end)
    os.close(read_end)
    writers[pid] = write_end
    pidfds[os.pidfd_open(pid)] = pid
    return pid


def serve(reply_fd: int) -> int:
    """The launcher's loop: fork on request, report ends, exit at stdin EOF."""
    import agentrt.boot.process  # noqa: F401  (the imports every child would pay for)

    writers: dict[int, int] = {}  # child pid -> write end of its stdin pipe
    pidfds: dict[int, int] = {}  # pidfd -> child pid
    reply = os.fdopen(reply_fd, "w", buffering=1)
    pending = b""  # read from stdin with os.read: a buffered reader would hide lines from select
    open_stdin = True
    while open_stdin or pidfds:
        watched = [*pidfds, *([0] if open_stdin else [])]
        readable, _, _ = select.select(watched, [], [])
        for fd in readable:
            if fd == 0:
                data = os.read(0, 65536)
                if not data:
                    open_stdin = False
                    for writer in writers.values():
                        os.close(writer)
                    writers.clear()
                    continue
                *lines, pending = (pending + data).split(b"\n")
                for line in lines:
                    request = json.loads(line)
                    pid = _fork_child(request["args"], request["env"], writers, pidfds, reply)
                    reply.write(json.dumps({"id": request["id"], "pid": pid}) + "\n")
            else:
                pid = pidfds.pop(fd)
                os.close(fd)
                _, status = os.waitpid(pid, 0)
                with contextlib.suppress(KeyError):
                    os.close(writers.pop(pid))
                code = os.waitstatus_to_exitcode(status)
                reply.write(json.dumps({"pid": pid, "code": code}) + "\n")
    reply.close()
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m agentrt.boot.launcher --reply-fd N``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m agentrt.boot.launcher")
    parser.add_argument("--reply-fd", type=int, required=True)
    args = parser.parse_args(argv)
    # Boot signals the children itself; the launcher ends at stdin EOF, once boot
    # is gone, so a signal to boot's whole process group does not orphan them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    return serve(args.reply_fd)


if __name__ == "__main__":
    sys.exit(main())
