"""Two containers in two Linux network namespaces joined by a veth pair (issue 3).

The namespaces stand in for two machines: each has only its own loopback and
one end of the veth, with an address of the test's own, so every message crosses
a real network interface. The test removes its processes and namespaces
whatever happens; without root or ``ip`` it is skipped with the reason.
"""

from __future__ import annotations

import asyncio
import os
import random
import shutil
import signal
import subprocess
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from .conftest import HERE, PLATFORM

pytestmark = pytest.mark.integration


@dataclass
class Netns:
    """Two namespaces ``a`` and ``b`` with addresses ``a_ip`` and ``b_ip`` on one veth."""

    a: str
    b: str
    a_ip: str
    b_ip: str
    processes: list[subprocess.Popen[str]] = field(default_factory=list)

    def run(self, ns: str, *args: str) -> subprocess.Popen[str]:
        """Start ``python -m agentrt.cli ARGS`` inside namespace ``ns``."""
        process = subprocess.Popen(
            ["ip", "netns", "exec", ns, sys.executable, "-m", "agentrt.cli", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.processes.append(process)
        return process


def ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True, timeout=30)


@pytest.fixture
def netns(tmp_path: Path) -> Iterator[Netns]:
    if os.geteuid() != 0 or shutil.which("ip") is None:
        reason = "needs root and iproute2's ip to create network namespaces"
        print(f"skipping the network-namespace test: {reason}")
        pytest.skip(reason)
    tag = f"{os.getpid() % 100000}"
    subnet = random.randint(100, 249)
    env = Netns(f"agentrt-a-{tag}", f"agentrt-b-{tag}", f"10.231.{subnet}.1", f"10.231.{subnet}.2")
    veth_a, veth_b = f"art{tag}a", f"art{tag}b"
    try:
        try:
            ip("netns", "add", env.a)
            ip("netns", "add", env.b)
        except subprocess.CalledProcessError as error:
            reason = f"ip netns add is not allowed here: {error.stderr.strip()}"
            print(f"skipping the network-namespace test: {reason}")
            pytest.skip(reason)
        ip("link", "add", veth_a, "type", "veth", "peer", "name", veth_b)
        ip("link", "set", veth_a, "netns", env.a)  # move before addressing
        ip("link", "set", veth_b, "netns", env.b)
        for ns, dev, addr in ((env.a, veth_a, env.a_ip), (env.b, veth_b, env.b_ip)):
            ip("-n", ns, "addr", "add", f"{addr}/24", "dev", dev)
            ip("-n", ns, "link", "set", "lo", "up")  # lo is down in a new namespace
            ip("-n", ns, "link", "set", dev, "up")
        shutil.copy(HERE / "itagents.py", tmp_path / "itagents.py")
        yield env
    finally:
        for process in env.processes:  # deleting a namespace does not end its processes
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for process in env.processes:
            try:
                process.communicate(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.communicate()
        for ns in (env.a, env.b):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=30)


async def test_messages_cross_a_veth_between_two_namespaces(netns: Netns, tmp_path: Path) -> None:
    # Namespace a runs a boot (the echo agent in a child process); namespace b joins
    # it as a peer, learns the echo's own endpoint through the boot (gossip) and
    # talks to it directly over the veth.
    a_endpoint = f"tcp/{netns.a_ip}:7447"
    toml = tmp_path / "a.toml"
    toml.write_text(
        f'[platform]\nname = "{PLATFORM}"\nlisten = ["{a_endpoint}"]\n'
        '[[agents]]\nname = "echo"\nclass = "itagents:EchoAgent"\n'
        'args = { greeting = "from a: " }\n'
    )
    boot = netns.run(netns.a, "boot", "--agents", str(toml))
    send = netns.run(
        netns.b,
        "send",
        "--to",
        "echo",
        "--content",
        "hello",
        "--wait-live",
        "30",
        "--wait-reply",
        "30",
        "--platform",
        PLATFORM,
        "--mode",
        "peer",
        "--connect",
        a_endpoint,
        "--listen",
        f"tcp/{netns.b_ip}:0",
    )
    out, err = await asyncio.to_thread(send.communicate, None, 90)
    if send.returncode != 0:
        boot.terminate()
        raise AssertionError(f"send: {out} {err}\nboot: {boot.communicate(timeout=10)}")
    assert "echo -> cli-" in out and "inform" in out and "from a: hello" in out

    ps = netns.run(
        netns.b, "ps", "--format", "json", "--platform", PLATFORM, "--connect", a_endpoint
    )
    listing, err = await asyncio.to_thread(ps.communicate, None, 60)
    assert ps.returncode == 0, err
    assert f'"aid": "echo@{PLATFORM}"' in listing
    boot.send_signal(signal.SIGTERM)
    boot_out, _ = await asyncio.to_thread(boot.communicate, None, 60)
    assert boot.returncode == 0
    assert "all 1 agents live" in boot_out


def test_the_namespaces_are_gone_afterwards() -> None:
    listing = subprocess.run(["ip", "netns", "list"], capture_output=True, text=True).stdout
    assert f"agentrt-a-{os.getpid() % 100000}" not in listing
