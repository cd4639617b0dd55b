"""Contract Net benchmark: one initiator, 100 responders, time per full round.

A round is one :class:`~agentrt.protocols.ContractNetInitiator` conversation
from its CFP to the winner's final INFORM: 1 CFP to every responder, 100
PROPOSEs, 99 REJECT_PROPOSALs and 1 ACCEPT_PROPOSAL, 1 INFORM. The script
prints the median and p90 of 20 rounds (after 2 warm-up rounds) for

1. all 101 agents in one process (one container, in-memory transport);
2. the initiator in this process and the 100 responders spread over 4 OS
   processes (25 each) over zenoh on loopback (explicit endpoints, multicast
   scouting off).

Issue 4 states no figure to beat. For scale the script prints the ratio to a
derived reference: SPADE 4.1 moves about 2,660 ACL messages/s across processes
on this class of machine (``/work/shared/notes/agent-platforms.md`` section 4),
so the 202 message deliveries of a round would take about 76 ms there, before any
protocol logic.

Run: ``.venv/bin/python benchmarks/contract_net.py [--rounds 20] [--responders 100]
[--processes 4]``.
"""

from __future__ import annotations

import argparse
import asyncio
import socket
import statistics
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agentrt import AID, ACLMessage, Agent, Container, Performative, RealClock  # noqa: E402
from agentrt.protocols import (  # noqa: E402
    Accept,
    ContractNetInitiator,
    ContractNetResponder,
    Decision,
    Round,
)
from agentrt.transport.directory import wait_joined  # noqa: E402
from agentrt.transport.zenoh_transport import ZenohTransport  # noqa: E402

PLATFORM = "bench"
WARMUP = 2
SPADE_MSGS_PER_S = 2_660
DEADLINE = 30.0  # seconds; a safety net, never reached in a healthy run


class Bidder(Agent):
    """Bids a price derived from its name; informs when it wins."""

    async def setup(self) -> None:
        price = str(sum(map(ord, self.name)) % 97 + 1)

        async def bid(cfp: ACLMessage) -> ACLMessage:
            return cfp.create_reply(Performative.PROPOSE, price)

        ContractNetResponder(on_cfp=bid).start(self)


async def cheapest(round: Round) -> Decision:
    return Accept([min(round.proposals, key=lambda p: float(str(p.content)))])


def bidder_names(count: int) -> list[str]:
    return [f"bidder{i:03d}" for i in range(count)]


async def rounds(boss: Agent, names: Sequence[str], count: int) -> list[float]:
    """Run ``WARMUP + count`` Contract Nets; the durations of the last ``count``, in seconds."""
    receivers = tuple(AID(n) for n in names)
    times: list[float] = []
    for i in range(WARMUP + count):
        cfp = ACLMessage(Performative.CFP, receivers=receivers, content=f"task {i}")
        initiator = ContractNetInitiator(cfp, timeout=DEADLINE, decide=cheapest)
        start = time.perf_counter()
        result = await initiator.start(boss).result()
        elapsed = time.perf_counter() - start
        if len(result.rounds[0].proposals) != len(names) or len(result.informs) != 1:
            raise RuntimeError(f"round {i} incomplete: {result.timed_out=} {result.failures=}")
        if i >= WARMUP:
            times.append(elapsed)
    return times


async def one_process(responders: int, count: int) -> list[float]:
    async with Container(platform=PLATFORM, clock=RealClock()) as container:
        for name in bidder_names(responders):
            await container.start(Bidder(name))
        boss = await container.start(Agent("boss"))
        return await rounds(boss, bidder_names(responders), count)


async def many_processes(responders: int, processes: int, count: int) -> list[float]:
    endpoint = free_endpoint()
    names = bidder_names(responders)
    groups = [names[i::processes] for i in range(processes)]
    transport = ZenohTransport(listen=[endpoint], platform=PLATFORM)
    children: list[subprocess.Popen[bytes]] = []
    try:
        async with Container(platform=PLATFORM, transport=transport, clock=RealClock()) as c:
            boss = await c.start(Agent("boss"))
            for group in groups:
                command = [sys.executable, __file__, "--child", endpoint, *group]
                children.append(
                    await asyncio.to_thread(subprocess.Popen, command, stdin=subprocess.PIPE)
                )
            await wait_joined(transport.ams, names)
            return await rounds(boss, names, count)
    finally:
        for child in children:
            assert child.stdin is not None
            child.stdin.close()  # the child's signal to leave cleanly
        for child in children:
            try:
                await asyncio.to_thread(child.wait, 30)
            except subprocess.TimeoutExpired:
                child.kill()
                child.wait()
        await transport.aclose()


async def child(endpoint: str, names: Sequence[str]) -> None:
    """Host ``names`` as bidders until stdin closes, then leave cleanly."""
    transport = ZenohTransport(connect=[endpoint], listen=["tcp/127.0.0.1:0"], platform=PLATFORM)
    try:
        async with Container(platform=PLATFORM, transport=transport, clock=RealClock()) as c:
            for name in names:
                await c.start(Bidder(name))
            await asyncio.to_thread(sys.stdin.buffer.read)
    finally:
        await transport.aclose()


def free_endpoint() -> str:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{sock.getsockname()[1]}"


def report(label: str, responders: int, times: Sequence[float]) -> None:
    """Print the median and p90 round time and the ratio to the derived SPADE reference."""
    median = statistics.median(times) * 1000
    p90 = sorted(times)[int(0.9 * (len(times) - 1))] * 1000
    messages = 2 * responders + 2  # CFP deliveries, answers, verdicts, the INFORM
    spade_ms = messages / SPADE_MSGS_PER_S * 1000
    print(
        f"{label}: median {median:.2f} ms per round, p90 {p90:.2f} ms "
        f"({len(times)} rounds); derived SPADE reference {spade_ms:.0f} ms, "
        f"ratio {median / spade_ms:.3f}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--responders", type=int, default=100)
    parser.add_argument("--processes", type=int, default=4)
    parser.add_argument("--child", nargs="+", metavar=("ENDPOINT", "NAME"), help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        asyncio.run(child(args.child[0], args.child[1:]))
        return 0
    print(f"Contract Net, 1 initiator, {args.responders} responders")
    times = asyncio.run(one_process(args.responders, args.rounds))
    report("one process, in-memory transport", args.responders, times)
    times = asyncio.run(many_processes(args.responders, args.processes, args.rounds))
    report(f"{args.processes} responder processes + initiator, zenoh", args.responders, times)
    return 0


if __name__ == "__main__":
    sys.exit(main())
