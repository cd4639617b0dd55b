"""Boot benchmark: ``agentrt boot`` of N single-agent processes until all are live.

Writes a boot file of N agents (each in its own OS process) to a temporary
folder, runs ``agentrt boot --agents`` on it, and measures
- the time from starting ``agentrt boot`` to its "all N agents live" line,
- the time boot itself reports (from its first child's start),
- the memory of one agent process (PSS and USS, from /proc),
- the CPU an agent process used until all were live (its import and start-up:
  N of them on this machine's cores bound the boot time from below),
then stops boot with SIGTERM and checks it exits 0 with no child left.
Prints medians over the runs and the ratio to the issue's target (50 processes
live within 3 s) and to SPADE 4.1 (3.3 s for 50 agents in one process) and
osBrain (3.2 s, one process each).

Then, in a booted run of two agent processes, the ACL request/reply round trip
between them (a pinger and an echo, ``--round-trips`` of them after 100 warm-up
ones), which is what the topology costs per message.

``--launcher on|off|both`` (default both): agent processes forked from boot's
pre-imported launcher, or a fresh interpreter each (``launcher = false``).

``--topology router`` (boot's default: boot is the zenoh router, agents are its
clients) or ``mesh`` (peers linked directly through gossip); ``--topology both``
measures one after the other. The load average is printed with the figures.

Run: ``.venv/bin/python benchmarks/boot.py [--agents 50] [--runs 3] [--topology both]``.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = 3.0
SPADE_S = 3.3
OSBRAIN_S = 3.2

AGENT_MODULE = '''
import statistics
import time

from agentrt import ACLMessage, Agent, CyclicBehaviour, OneShotBehaviour, Performative
from agentrt.acl import AID
from agentrt.transport.directory import AMSEventKind


class Idle(Agent):
    """An agent with no behaviours: it only lives in the white pages."""


class Echo(CyclicBehaviour):
    async def run(self) -> None:
        msg = await self.receive()
        if msg is not None:
            await self.send(msg.create_reply(Performative.INFORM, msg.content))


class EchoAgent(Agent):
    async def setup(self) -> None:
        self.add_behaviour(Echo())


class Ping(OneShotBehaviour):
    async def run(self) -> None:
        async with await self.agent.ams.subscribe() as events:
            if not await self.agent.ams.search(aid="echo"):
                async for event in events:
                    if event.kind is AMSEventKind.JOINED and event.entry.aid.name == "echo":
                        break
        rtts = []
        count = int(self.agent.arguments["round_trips"])
        for i in range(count + 100):
            start = time.perf_counter()
            await self.send(ACLMessage(Performative.REQUEST, receivers=(AID("echo"),), content="x"))
            await self.receive()
            if i >= 100:
                rtts.append((time.perf_counter() - start) * 1000)
        rtts.sort()
        p99 = rtts[min(len(rtts) - 1, round(0.99 * len(rtts)) - 1)]
        print(f"rtt median {statistics.median(rtts):.3f} ms p99 {p99:.3f} ms", flush=True)


class Pinger(Agent):
    async def setup(self) -> None:
        self.add_behaviour(Ping())
'''


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def memory_kib(pid: int) -> tuple[int, int]:
    """(PSS, USS) of a process in KiB, from /proc/PID/smaps_rollup."""
    fields: dict[str, int] = {}
    for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[1].isdigit():
            fields[parts[0].rstrip(":")] = int(parts[1])
    uss = fields.get("Private_Clean", 0) + fields.get("Private_Dirty", 0)
    return fields.get("Pss", 0), uss


def platform_table(topology: str, launcher: bool = True) -> str:
    return (
        f'[platform]\nname = "bench"\nlisten = ["tcp/127.0.0.1:{free_port()}"]\n'
        f'topology = "{topology}"\nlauncher = {str(launcher).lower()}\n'
    )


def children_of(pid: int) -> list[str]:
    return subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout.split()


def agent_processes(pid: int) -> list[str]:
    """The agent processes under boot ``pid``: its children, or its launcher's."""
    found = []
    for child in children_of(pid):
        if b"agentrt.boot.launcher" in Path(f"/proc/{child}/cmdline").read_bytes():
            found += children_of(int(child))  # forked children keep the launcher's argv
        else:
            found.append(child)
    return found


def cpu_s(pid: int) -> float:
    """User + system CPU seconds a process has used, from /proc/PID/stat."""
    fields = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


Run = tuple[float, float, tuple[int, int], float, float]
"""(wall s, reported s, (PSS, USS) KiB, CPU s of one agent process, CPU s of boot)."""


def start_boot(toml: Path) -> subprocess.Popen[str]:
    """``agentrt boot --agents TOML`` with its output piped."""
    return subprocess.Popen(
        [sys.executable, "-m", "agentrt.cli", "boot", "--agents", str(toml)],
        stdout=subprocess.PIPE,
        text=True,
    )


def line_starting(boot: subprocess.Popen[str], prefix: str, what: str) -> str:
    """The first line boot prints that starts with ``prefix``."""
    assert boot.stdout is not None
    while line := boot.stdout.readline():
        if line.startswith(prefix):
            return line
    raise RuntimeError(f"boot ended before {what}")


def stop_boot(boot: subprocess.Popen[str]) -> int:
    """SIGTERM boot and return its exit code."""
    boot.send_signal(signal.SIGTERM)
    code = boot.wait(timeout=60)
    assert boot.stdout is not None
    boot.stdout.close()
    return code


def one_run(folder: Path, agents: int, topology: str, launcher: bool) -> Run:
    toml = folder / "boot.toml"
    lines = [platform_table(topology, launcher)]
    for i in range(agents):
        lines.append(f'[[agents]]\nname = "a{i}"\nclass = "idle:Idle"\n')
    toml.write_text("\n".join(lines))
    start = time.perf_counter()
    boot = start_boot(toml)
    try:
        line = line_starting(boot, f"all {agents} agents live", "all agents were live")
        wall = time.perf_counter() - start
        reported = float(re.findall(r"\(([\d.]+) s\)", line)[0])
        children = agent_processes(boot.pid)
        everyone = [*children_of(boot.pid), *children]  # with the launcher, if any
        assert len(children) == agents, children
        memory = memory_kib(int(children[0]))
        cpu = statistics.median(cpu_s(int(pid)) for pid in children)
        boot_cpu = cpu_s(boot.pid)
    finally:
        code = stop_boot(boot)
    left = [pid for pid in everyone if Path(f"/proc/{pid}").exists()]
    if code != 0 or left:
        raise RuntimeError(f"boot exited {code}, children left: {left}")
    return wall, reported, memory, cpu, boot_cpu


def round_trip(folder: Path, topology: str, round_trips: int, launcher: bool) -> str:
    """Boot a pinger and an echo (two processes); the pinger's RTT line."""
    toml = folder / "rtt.toml"
    toml.write_text(
        platform_table(topology, launcher)
        + '[[agents]]\nname = "echo"\nclass = "idle:EchoAgent"\n'
        + '[[agents]]\nname = "pinger"\nclass = "idle:Pinger"\n'
        + f"args = {{ round_trips = {round_trips} }}\n"
    )
    boot = start_boot(toml)
    try:
        return line_starting(boot, "rtt ", "the pinger reported").strip()
    finally:
        code = stop_boot(boot)
        if code != 0:
            raise RuntimeError(f"boot exited {code}")


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=50)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--round-trips", type=int, default=2000)
    parser.add_argument("--topology", choices=("router", "mesh", "both"), default="router")
    parser.add_argument("--launcher", choices=("on", "off", "both"), default="both")
    args = parser.parse_args()
    topologies = ("router", "mesh") if args.topology == "both" else (args.topology,)
    launchers = (True, False) if args.launcher == "both" else (args.launcher == "on",)
    medians: dict[bool, float] = {}
    for topology in topologies:
        for launcher in launchers:
            medians[launcher] = measure(args, topology, launcher)
        if len(medians) == 2:
            print(
                f"  launcher vs a fresh interpreter per process ({topology!r}): "
                f"{medians[False] / medians[True]:.2f}x faster"
            )
    return 0


def measure(args: argparse.Namespace, topology: str, launcher: bool) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        (folder / "idle.py").write_text(AGENT_MODULE)
        before = load()
        runs = [one_run(folder, args.agents, topology, launcher) for _ in range(args.runs)]
        after = load()
        rtt = round_trip(folder, topology, args.round_trips, launcher)
    walls = [r[0] for r in runs]
    reported = [r[1] for r in runs]
    pss, uss = runs[-1][2]
    wall = statistics.median(walls)
    print(
        f"agentrt boot of {args.agents} single-agent processes, topology {topology!r}, "
        f"{'forked by the launcher' if launcher else 'a fresh interpreter each'}, "
        f"{args.runs} runs (load average before {before}, after {after}):"
    )
    print(
        f"  all live in the AMS, from starting boot: median {wall:.2f} s "
        f"(runs: {', '.join(f'{w:.2f}' for w in walls)})"
    )
    print(
        f"  as boot reports it (from its first child): median {statistics.median(reported):.2f} s"
    )
    print(f"  one agent process: PSS {pss / 1024:.1f} MiB, USS {uss / 1024:.1f} MiB")
    cpu = statistics.median(r[3] for r in runs)
    cores = os.cpu_count() or 1
    print(
        f"  CPU per agent process until all live: median {cpu:.2f} s; "
        f"{args.agents} x that / {cores} cores = {args.agents * cpu / cores:.2f} s"
    )
    boot_cpu = statistics.median(r[4] for r in runs)
    print(f"  CPU of boot itself (router, supervisor, imports) until all live: {boot_cpu:.2f} s")
    print(
        f"  ratio to the target 3 s: {wall / TARGET_S:.2f}"
        f" ({'met' if wall <= TARGET_S else 'NOT met'})"
    )
    print(
        f"  vs SPADE 4.1 (3.3 s): {SPADE_S / wall:.1f}x faster; vs osBrain (3.2 s): "
        f"{OSBRAIN_S / wall:.1f}x faster"
    )
    print("  exit code after SIGTERM: 0, no process left (checked every run)")
    print(f"  ACL request/reply between two booted agent processes: {rtt}")
    return wall


if __name__ == "__main__":
    sys.exit(main())
