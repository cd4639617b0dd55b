# mypy: disallow-untyped-calls=False
# (zenoh-python 1.10's stubs leave undeclare()/close() unannotated.)
"""Messaging benchmark: raw zenoh-python versus agentrt ACL, two OS processes.

Prints, in one run, the round-trip time (median, p99), the driving process's CPU
time per round trip (all threads) and the one-way throughput of
1. raw zenoh-python with a blocking ``recv`` (the floor we sit on),
2. raw zenoh-python with the asyncio hand-off agentrt uses (a zenoh FIFO channel
   fed into a ``LoopBridge``),
3. agentrt ACL request/reply between two agent processes over ``ZenohTransport``,
and the ratios of agentrt to (2) and to the issue's baselines (SPADE 4.1 across
processes: 2.2 ms median RTT, p99 3.8 ms; target >= 50,000 ACL messages/s).

Run: ``.venv/bin/python benchmarks/messaging.py [--round-trips N] [--messages N] [--repeat N]``
(each configuration runs ``--repeat`` times, interleaved; the best run is printed).
Every process uses explicit loopback endpoints with multicast scouting off. Like
with like: every row puts the same number of bytes per message (the ACL request
is encoded to the raw payload's 200 bytes), with congestion control BLOCK on a
publisher declared once, and both asyncio rows hand samples over the same way
(``LoopBridge.feed``: a FIFO channel drained in batches by one thread per subscription).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Coroutine, Sequence
from importlib.util import find_spec
from pathlib import Path
from typing import TypeVar

import zenoh

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agentrt import (  # noqa: E402
    AID,
    ACLMessage,
    Agent,
    Container,
    CyclicBehaviour,
    OneShotBehaviour,
    Performative,
)
from agentrt.acl import codec  # noqa: E402
from agentrt.transport import event_loop  # noqa: E402
from agentrt.transport.zenoh_bridge import LoopBridge  # noqa: E402
from agentrt.transport.zenoh_config import ZenohSettings, open_session  # noqa: E402
from agentrt.transport.zenoh_transport import ZenohTransport  # noqa: E402

T = TypeVar("T")

PAYLOAD = b"x" * 200
SPADE_RTT_MEDIAN_MS = 2.2
SPADE_RTT_P99_MS = 3.8
TARGET_RTT_MS = 0.5
TARGET_MSGS_PER_S = 50_000
SPADE_MSGS_PER_S = 2_700


def run_loop(coro: Coroutine[object, object, T], loop: str) -> T:
    """Run ``coro`` on the standard asyncio loop or on uvloop's (as agentrt's ``run`` does)."""
    return event_loop.run(coro, "uvloop" if loop == "uvloop" else "asyncio")


def uvloop_available() -> bool:
    return find_spec("uvloop") is not None


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def percentile(values: Sequence[float], q: float) -> float:
    """The q-th percentile (0..100) of values, nearest rank."""
    ordered = sorted(values)
    index = min(len(ordered) - 1, max(0, round(q / 100 * len(ordered)) - 1))
    return ordered[index]


def settings(listen: str | None, connect: str | None) -> ZenohSettings:
    return ZenohSettings(
        listen=(listen,) if listen else ("tcp/127.0.0.1:0",),
        connect=(connect,) if connect else (),
    )


# -- raw zenoh-python, echo side (child process) --------------------------------
def raw_echo(connect: str, use_asyncio: bool, loop: str) -> int:
    """Echo every ping on ``bench/pong``; count ``bench/flood`` and report on ``bench/done``."""
    session = open_session(settings(None, connect))
    try:
        if use_asyncio:
            run_loop(_raw_echo_async(session), loop)
        else:
            _raw_echo_blocking(session)
    finally:
        session.close()
    return 0


def _raw_echo_blocking(session: zenoh.Session) -> None:
    pong = session.declare_publisher("bench/pong", congestion_control=zenoh.CongestionControl.BLOCK)
    done = session.declare_publisher("bench/done", congestion_control=zenoh.CongestionControl.BLOCK)
    pings = session.declare_subscriber("bench/ping", zenoh.handlers.FifoChannel(1024))
    floods = session.declare_subscriber("bench/flood", zenoh.handlers.FifoChannel(65536))
    token = session.liveliness().declare_token("bench/ready")
    try:
        while True:
            sample = pings.handler.recv()
            payload = sample.payload.to_bytes()
            if payload == b"flood":
                break
            if payload == b"stop":
                return
            pong.put(payload)
        expected = int(sample.attachment.to_string()) if sample.attachment else 0
        count = 0
        while count < expected:
            floods.handler.recv()
            count += 1
        done.put(str(count).encode())
        while pings.handler.recv().payload.to_bytes() != b"stop":
            pass
    finally:
        token.undeclare()
        pings.undeclare()
        floods.undeclare()


async def _raw_echo_async(session: zenoh.Session) -> None:
    loop = asyncio.get_running_loop()
    pings: LoopBridge[zenoh.Sample] = LoopBridge(loop, 1024)
    floods: LoopBridge[zenoh.Sample] = LoopBridge(loop, 65536)
    pong = session.declare_publisher("bench/pong", congestion_control=zenoh.CongestionControl.BLOCK)
    done = session.declare_publisher("bench/done", congestion_control=zenoh.CongestionControl.BLOCK)
    sub_p = session.declare_subscriber("bench/ping", zenoh.handlers.FifoChannel(1024))
    sub_f = session.declare_subscriber("bench/flood", zenoh.handlers.FifoChannel(65536))
    pings.feed(sub_p.handler, _same, "bench/ping")
    floods.feed(sub_f.handler, _same, "bench/flood")
    token = session.liveliness().declare_token("bench/ready")
    try:
        while True:
            sample = await pings.get()
            payload = sample.payload.to_bytes()
            if payload == b"flood":
                break
            if payload == b"stop":
                return
            pong.put(payload)
        expected = int(sample.attachment.to_string()) if sample.attachment else 0
        count = 0
        while count < expected:
            await floods.get()
            count += 1
        done.put(str(count).encode())
        while (await pings.get()).payload.to_bytes() != b"stop":
            pass
    finally:
        pings.close()
        floods.close()
        token.undeclare()
        sub_p.undeclare()
        sub_f.undeclare()


def _same(sample: zenoh.Sample) -> zenoh.Sample:
    """The raw rows hand zenoh's samples over as they are."""
    return sample


# -- raw zenoh-python, driving side (this process) ------------------------------
def raw_run(
    use_asyncio: bool, round_trips: int, messages: int, loop: str = "asyncio"
) -> dict[str, float]:
    """Start an echo child, measure RTT and one-way throughput, stop it."""
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    session = open_session(settings(endpoint, None))
    child: subprocess.Popen[bytes] | None = None
    try:
        ready = session.liveliness().declare_subscriber(
            "bench/ready", zenoh.handlers.FifoChannel(8), history=True
        )
        child = subprocess.Popen(  # noqa: ASYNC220 (the benchmark starts one child)
            [sys.executable, __file__, "--role", "raw-echo", "--connect", endpoint]
            + (["--asyncio", "--loop", loop] if use_asyncio else [])
        )
        ready.handler.recv()
        ready.undeclare()
        if use_asyncio:
            return run_loop(_raw_drive_async(session, round_trips, messages), loop)
        return _raw_drive_blocking(session, round_trips, messages)
    finally:
        session.close()
        if child is not None:
            child.wait(timeout=10)


def _raw_drive_blocking(
    session: zenoh.Session, round_trips: int, messages: int
) -> dict[str, float]:
    ping = session.declare_publisher("bench/ping", congestion_control=zenoh.CongestionControl.BLOCK)
    flood = session.declare_publisher(
        "bench/flood", congestion_control=zenoh.CongestionControl.BLOCK
    )
    pongs = session.declare_subscriber("bench/pong", zenoh.handlers.FifoChannel(1024))
    dones = session.declare_subscriber("bench/done", zenoh.handlers.FifoChannel(8))
    try:
        rtts: list[float] = []
        for i in range(round_trips + 100):
            if i == 100:  # warm-up discarded
                cpu = time.process_time()
            start = time.perf_counter()
            ping.put(PAYLOAD)
            pongs.handler.recv()
            if i >= 100:
                rtts.append((time.perf_counter() - start) * 1000)
        cpu_us = (time.process_time() - cpu) / round_trips * 1e6
        start = time.perf_counter()
        ping.put(b"flood", attachment=str(messages))
        for _ in range(messages):
            flood.put(PAYLOAD)
        received = int(dones.handler.recv().payload.to_string())
        elapsed = time.perf_counter() - start
        ping.put(b"stop")
        return summary(rtts, received / elapsed, cpu_us)
    finally:
        pongs.undeclare()
        dones.undeclare()


async def _raw_drive_async(
    session: zenoh.Session, round_trips: int, messages: int
) -> dict[str, float]:
    loop = asyncio.get_running_loop()
    pongs: LoopBridge[zenoh.Sample] = LoopBridge(loop, 1024)
    dones: LoopBridge[zenoh.Sample] = LoopBridge(loop, 8)
    ping = session.declare_publisher("bench/ping", congestion_control=zenoh.CongestionControl.BLOCK)
    flood = session.declare_publisher(
        "bench/flood", congestion_control=zenoh.CongestionControl.BLOCK
    )
    sub_p = session.declare_subscriber("bench/pong", zenoh.handlers.FifoChannel(1024))
    sub_d = session.declare_subscriber("bench/done", zenoh.handlers.FifoChannel(8))
    pongs.feed(sub_p.handler, _same, "bench/pong")
    dones.feed(sub_d.handler, _same, "bench/done")
    try:
        rtts: list[float] = []
        for i in range(round_trips + 100):
            if i == 100:
                cpu = time.process_time()
            start = time.perf_counter()
            ping.put(PAYLOAD)
            await pongs.get()
            if i >= 100:
                rtts.append((time.perf_counter() - start) * 1000)
        cpu_us = (time.process_time() - cpu) / round_trips * 1e6
        start = time.perf_counter()
        ping.put(b"flood", attachment=str(messages))
        for _ in range(messages):
            flood.put(PAYLOAD)
        received = int((await dones.get()).payload.to_string())
        elapsed = time.perf_counter() - start
        ping.put(b"stop")
        return summary(rtts, received / elapsed, cpu_us)
    finally:
        pongs.close()
        dones.close()
        sub_p.undeclare()
        sub_d.undeclare()


def summary(rtts_ms: Sequence[float], per_second: float, cpu_us: float) -> dict[str, float]:
    """``cpu_us``: CPU time of the driving process (all its threads) per round trip.

    Read it beside the RTT to see where the work goes (the Python loop, or
    zenoh's and the hand-off's threads); like the RTT it grows with the load of
    the other processes on a shared machine, so compare rows of one run only.
    """
    return {
        "median_ms": statistics.median(rtts_ms),
        "p99_ms": percentile(rtts_ms, 99),
        "msgs_per_s": per_second,
        "cpu_us": cpu_us,
    }


def best(rows: Sequence[dict[str, float]]) -> dict[str, float]:
    """The run with the lowest median RTT (with its p99), the highest throughput, the least CPU."""
    fastest = min(rows, key=lambda row: row["median_ms"])
    return {
        **fastest,
        "msgs_per_s": max(row["msgs_per_s"] for row in rows),
        "cpu_us": min(row["cpu_us"] for row in rows),
    }


def print_row(name: str, row: dict[str, float]) -> None:
    print(
        f"{name:<34} RTT median {row['median_ms']:.3f} ms  p99 {row['p99_ms']:.3f} ms  "
        f"one-way {row['msgs_per_s']:,.0f} msg/s  driver CPU {row['cpu_us']:.0f} us/RT"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--role", default="drive", help=argparse.SUPPRESS)
    parser.add_argument("--connect", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--asyncio", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--loop", default="asyncio", help=argparse.SUPPRESS)
    parser.add_argument("--round-trips", type=int, default=2000)
    parser.add_argument("--messages", type=int, default=100_000)
    parser.add_argument(
        "--repeat", type=int, default=3, help="runs per configuration (best counts)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object instead")
    args = parser.parse_args(argv)
    if args.role == "raw-echo":
        return raw_echo(args.connect, args.asyncio, args.loop)
    if args.role == "acl-echo":
        profile = os.environ.get("AGENTRT_BENCH_PROFILE")  # a file: profile the echo side
        if profile:
            import cProfile

            with cProfile.Profile() as profiler:
                code = run_loop(acl_echo(args.connect, args.messages), args.loop)
            profiler.dump_stats(profile)
            return code
        return run_loop(acl_echo(args.connect, args.messages), args.loop)

    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    rt, n = args.round_trips, args.messages
    runs: dict[str, Callable[[], dict[str, float]]] = {
        "raw zenoh-python, blocking recv": lambda: raw_run(False, rt, n),
        "raw zenoh-python, asyncio hand-off": lambda: raw_run(True, rt, n),
        "agentrt ACL, two agent processes": lambda: run_loop(acl_run(rt, n), "asyncio"),
    }
    if uvloop_available():  # measured to weigh proposing uvloop as a dependency
        runs["raw zenoh-python, uvloop hand-off"] = lambda: raw_run(True, rt, n, "uvloop")
        runs["agentrt ACL, uvloop"] = lambda: run_loop(acl_run(rt, n, "uvloop"), "uvloop")
    # The machine is shared: each configuration runs --repeat times, interleaved so
    # that a burst of load hits every configuration alike, and the best run counts.
    samples: dict[str, list[dict[str, float]]] = {name: [] for name in runs}
    for _ in range(args.repeat):
        for name, measure in runs.items():
            samples[name].append(measure())
    results = {name: best(rows) for name, rows in samples.items()}
    if args.json:
        print(json.dumps(results))
        return 0
    print(f"best of {args.repeat} interleaved runs each; load average before: {load}")
    for name, row in results.items():
        print_row(name, row)
    report_ratios(results)
    report_uvloop(results)
    return 0


def report_uvloop(results: dict[str, dict[str, float]]) -> None:
    if "agentrt ACL, uvloop" not in results:
        print("uvloop not installed: its rows are skipped")
        return
    std, uv = results["agentrt ACL, two agent processes"], results["agentrt ACL, uvloop"]
    raw_uv = results["raw zenoh-python, uvloop hand-off"]
    rtt_share = uv["median_ms"] / std["median_ms"]
    vs_raw = uv["median_ms"] / raw_uv["median_ms"]
    rate_share = uv["msgs_per_s"] / std["msgs_per_s"]
    print(
        f"uvloop: agentrt RTT median {uv['median_ms']:.3f} ms = {rtt_share:.2f} of the standard"
        f" loop's, {vs_raw:.2f}x raw uvloop; one-way {rate_share:.2f}x the standard loop's"
    )


def report_ratios(results: dict[str, dict[str, float]]) -> None:
    raw = results["raw zenoh-python, asyncio hand-off"]
    acl = results["agentrt ACL, two agent processes"]
    median, p99, rate = acl["median_ms"], acl["p99_ms"], acl["msgs_per_s"]
    print()
    print(
        f"agentrt RTT median / raw zenoh (same asyncio hand-off): {median / raw['median_ms']:.2f}x"
        " (target <= 1.5x)"
    )
    print(
        f"agentrt driver CPU per round trip / raw zenoh asyncio: "
        f"{acl['cpu_us'] / raw['cpu_us']:.2f}x ({acl['cpu_us']:.0f} vs {raw['cpu_us']:.0f} us)"
    )
    print(
        f"agentrt RTT median / target 0.5 ms: {median / TARGET_RTT_MS:.2f}"
        f"  ({'met' if median < TARGET_RTT_MS else 'NOT met'})"
    )
    print(
        f"agentrt RTT vs SPADE 4.1 (2.2 ms median, 3.8 ms p99): "
        f"{SPADE_RTT_MEDIAN_MS / median:.1f}x faster median, {SPADE_RTT_P99_MS / p99:.1f}x p99"
    )
    print(
        f"agentrt one-way / target 50,000 msg/s: {rate / TARGET_MSGS_PER_S:.2f}"
        f"  ({'met' if rate >= TARGET_MSGS_PER_S else 'NOT met'});"
        f" / raw zenoh asyncio: {rate / raw['msgs_per_s']:.2f}; vs SPADE ~2,700 msg/s:"
        f" {rate / SPADE_MSGS_PER_S:.0f}x"
    )


# -- agentrt ACL between two agent processes ---------------------------------------
class BenchEcho(CyclicBehaviour):
    """Replies INFORM to every REQUEST; counts INFORMs and says "done" after ``expect``."""

    def __init__(self) -> None:
        super().__init__()
        self.count = 0
        self.expect = 0

    async def run(self) -> None:
        msg = await self.receive()
        if msg is None:
            return
        if msg.performative is Performative.REQUEST:
            await self.send(msg.create_reply(Performative.INFORM, msg.content))
        elif msg.performative is Performative.QUERY_IF:  # start of a flood: its size
            self.expect, self.count = int(str(msg.content)), 0
        elif msg.performative is Performative.INFORM:
            self.count += 1
            if self.count == self.expect:
                await self.send(msg.create_reply(Performative.CONFIRM, str(self.count)))


class EchoAgent(Agent):
    async def setup(self) -> None:
        self.add_behaviour(BenchEcho())


async def acl_echo(connect: str, max_flood: int) -> int:
    """The child: one container with the echo agent, until SIGTERM."""
    from agentrt.boot.stopping import stop_requested

    stop = stop_requested()
    transport = ZenohTransport(settings=settings(None, connect), platform="bench")
    try:
        async with Container(platform="bench", transport=transport, name="bench-echo") as c:
            # The mailbox drops the oldest message when full (the core's policy), so
            # it must hold a whole flood for the count to reach the total.
            await c.start(EchoAgent("echo", mailbox_size=max_flood + 1000))
            await stop.wait()
    finally:
        await transport.aclose()
    return 0


def acl_content(sender: AID, receiver: AID) -> str:
    """Content that makes the benchmark's encoded request as long as the raw ``PAYLOAD``.

    Like with like: both rows then put the same number of bytes on the wire
    (the reply, INFORM with the same content, differs by a few bytes).
    """
    envelope = ACLMessage(
        Performative.REQUEST,
        sender=sender,
        receivers=(receiver,),
        content="",
        conversation_id="bench",
        reply_with="r0000",
    )
    return "x" * max(0, len(PAYLOAD) - len(codec.dumps(envelope)))


class Driver(OneShotBehaviour):
    def __init__(self, round_trips: int, messages: int, done: asyncio.Future[dict[str, float]]):
        super().__init__()
        self.round_trips, self.messages, self.result = round_trips, messages, done

    async def run(self) -> None:
        echo = AID("echo", "bench")
        content = acl_content(self.agent.aid, echo)
        rtts: list[float] = []
        for i in range(self.round_trips + 100):
            if i == 100:
                cpu = time.process_time()
            start = time.perf_counter()
            await self.send(
                ACLMessage(
                    Performative.REQUEST,
                    receivers=(echo,),
                    content=content,
                    conversation_id="bench",
                    reply_with=f"r{i:04d}",
                )
            )
            await self.receive()
            if i >= 100:
                rtts.append((time.perf_counter() - start) * 1000)
        cpu_us = (time.process_time() - cpu) / self.round_trips * 1e6
        start = time.perf_counter()
        await self.send(
            ACLMessage(Performative.QUERY_IF, receivers=(echo,), content=str(self.messages))
        )
        # No sender: the core fills it in on every send, as for any agent's message.
        flood = ACLMessage(
            Performative.INFORM,
            receivers=(echo,),
            content=content,
            conversation_id="flood",
        )
        for _ in range(self.messages):
            await self.send(flood)
        await self.receive()
        rate = self.messages / (time.perf_counter() - start)
        self.result.set_result(summary(rtts, rate, cpu_us))


class DriverAgent(Agent):
    def __init__(self, name: str, driver: Driver) -> None:
        super().__init__(name)
        self.driver = driver

    async def setup(self) -> None:
        self.add_behaviour(self.driver)


async def acl_run(round_trips: int, messages: int, loop: str = "asyncio") -> dict[str, float]:
    """Start the echo agent's process, drive it from an agent here, stop it."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    transport = ZenohTransport(settings=settings(endpoint, None), platform="bench")
    child: subprocess.Popen[bytes] | None = None
    try:
        events = await transport.ams.subscribe()
        child = subprocess.Popen(  # noqa: ASYNC220 (the benchmark starts one child)
            [
                sys.executable,
                __file__,
                "--role",
                "acl-echo",
                "--connect",
                endpoint,
                "--messages",
                str(messages),
                "--loop",
                loop,
            ]
        )
        async for event in events:
            if event.entry.aid.name == "echo":
                break
        await events.aclose()
        done: asyncio.Future[dict[str, float]] = asyncio.get_running_loop().create_future()
        async with Container(platform="bench", transport=transport, name="bench-driver") as c:
            await c.start(DriverAgent("driver", Driver(round_trips, messages, done)))
            result = await done
        return result
    finally:
        if child is not None:
            child.terminate()
            child.wait(timeout=10)
        await transport.aclose()


if __name__ == "__main__":
    sys.exit(main())
