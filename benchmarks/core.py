"""Benchmarks of the in-process platform core (agents in one container, in-memory transport).

Run: ``python -m benchmarks.core`` (add ``--quick`` for a smoke run). Prints

* request/reply round-trip latency between two agents (median, p99), against
  SPADE 4.1's same-process 56 us measured on this machine (target < 30 us);
* one-way throughput of 10,000 messages from one agent to another;
* time and memory to start 10,000 agents (target < 2 s).

Figures are wall-clock on a real clock; run it on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import asyncio
import gc
import statistics
import time
from pathlib import Path

from agentrt import (
    AID,
    ACLMessage,
    Agent,
    Container,
    CyclicBehaviour,
    OneShotBehaviour,
    Performative,
)

SPADE_RTT_US = 56.0
TARGET_RTT_US = 30.0
SPADE_THROUGHPUT = 39_000.0
TARGET_START_S = 2.0


class Echo(CyclicBehaviour):
    """Answers every message with an INFORM carrying the same content."""

    async def run(self) -> None:
        msg = await self.receive()
        if msg is not None:
            await self.send(msg.create_reply(Performative.INFORM, content=msg.content))


class Pinger(OneShotBehaviour):
    """Times ``rounds`` request/reply round trips."""

    def __init__(self, rounds: int, warmup: int) -> None:
        super().__init__()
        self.rounds = rounds
        self.warmup = warmup
        self.samples_ns: list[int] = []

    async def run(self) -> None:
        request = ACLMessage(
            Performative.REQUEST,
            receivers=(AID("echo", "bench"),),
            content="x" * 200,
            protocol="fipa-request",
            conversation_id="rtt",
        )
        clock = time.perf_counter_ns
        for i in range(self.rounds + self.warmup):
            start = clock()
            await self.send(request)
            await self.receive()
            if i >= self.warmup:
                self.samples_ns.append(clock() - start)


class Sink(CyclicBehaviour):
    """Counts messages; records the time the last expected one arrives."""

    def __init__(self, expected: int) -> None:
        super().__init__()
        self.expected = expected
        self.count = 0
        self.last_ns = 0

    async def run(self) -> None:
        await self.receive()
        self.count += 1
        if self.count == self.expected:
            self.last_ns = time.perf_counter_ns()
            self.kill()


class Burst(OneShotBehaviour):
    """Sends ``n`` messages as fast as it can."""

    def __init__(self, n: int) -> None:
        super().__init__()
        self.n = n
        self.first_ns = 0

    async def run(self) -> None:
        msg = ACLMessage(Performative.INFORM, receivers=(AID("sink", "bench"),), content="x" * 200)
        self.first_ns = time.perf_counter_ns()
        for _ in range(self.n):
            await self.send(msg)


def _rss_bytes() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    return 0


async def bench_rtt(rounds: int) -> list[int]:
    """Round-trip samples in nanoseconds."""
    async with Container("bench") as container:
        echo = Agent("echo")
        echo.add_behaviour(Echo())
        await container.start(echo)
        pinger = Pinger(rounds, warmup=min(1000, rounds))
        ping = Agent("ping")
        ping.add_behaviour(pinger)
        await container.start(ping)
        await pinger.wait_ended()
    return pinger.samples_ns


async def bench_throughput(n: int) -> float:
    """Messages per second, first send to last receive."""
    async with Container("bench") as container:
        sink = Sink(n)
        receiver = Agent("sink", mailbox_size=n)
        receiver.add_behaviour(sink)
        await container.start(receiver)
        burst = Burst(n)
        sender = Agent("burst")
        sender.add_behaviour(burst)
        await container.start(sender)
        await sink.wait_ended()
    return n / ((sink.last_ns - burst.first_ns) / 1e9)


class _GCTimer:
    """Adds up the time the cyclic garbage collector runs (via ``gc.callbacks``)."""

    def __init__(self) -> None:
        self.total = 0.0
        self._began = 0.0

    def __call__(self, phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            self._began = time.perf_counter()
        else:
            self.total += time.perf_counter() - self._began


async def bench_start(n: int) -> tuple[float, float, int]:
    """Seconds (total, of which GC) and resident bytes to start ``n`` one-behaviour agents."""
    gc.collect()
    before = _rss_bytes()
    timer = _GCTimer()
    async with Container("bench") as container:
        gc.callbacks.append(timer)
        start = time.perf_counter()
        try:
            for i in range(n):
                agent = Agent(f"a{i}")
                agent.add_behaviour(Echo())
                await container.start(agent)
        finally:
            elapsed = time.perf_counter() - start
            gc.callbacks.remove(timer)
        used = _rss_bytes() - before
    return elapsed, timer.total, used


def main(quick: bool) -> None:
    """Run every benchmark and print its figures."""
    rounds = 2_000 if quick else 20_000
    samples = asyncio.run(bench_rtt(rounds))
    median_us = statistics.median(samples) / 1000
    p99_us = statistics.quantiles(samples, n=100)[98] / 1000
    print(
        f"in-process RTT over {rounds} round trips: median {median_us:.1f} us, p99 {p99_us:.1f} us"
    )
    print(
        f"  median vs SPADE {SPADE_RTT_US:.0f} us: {SPADE_RTT_US / median_us:.2f}x faster;"
        f" target < {TARGET_RTT_US:.0f} us: {'met' if median_us < TARGET_RTT_US else 'MISSED'}"
    )
    n = 10_000
    rate = asyncio.run(bench_throughput(n))
    print(f"one-way throughput, {n} messages: {rate:,.0f} msg/s")
    print(f"  vs SPADE same-process {SPADE_THROUGHPUT:,.0f} msg/s: {rate / SPADE_THROUGHPUT:.2f}x")
    agents = 1_000 if quick else 10_000
    elapsed, in_gc, used = asyncio.run(bench_start(agents))
    print(
        f"start {agents} agents: {elapsed:.2f} s ({elapsed / agents * 1e6:.0f} us each,"
        f" {in_gc:.2f} s of it in the garbage collector),"
        f" {used / 2**20:.1f} MiB resident ({used / agents / 1024:.1f} KiB each)"
    )
    if not quick:
        print(
            f"  target < {TARGET_START_S:.0f} s: {'met' if elapsed < TARGET_START_S else 'MISSED'}"
            f" ({TARGET_START_S / elapsed:.2f}x under)"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer rounds (a smoke run)")
    main(parser.parse_args().quick)
