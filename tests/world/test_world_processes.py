"""Real processes over real zenoh: the radio gate holds and the demo completes.

A router process enforces per-agent usrpwd credentials and ACL rules generated
for the run (:mod:`world.access`); the world, the agents and a hostile agent are
separate OS processes connecting to it on loopback, with multicast scouting off.
No test sleeps: each waits for a line a process prints, or for a process to end.
"""

from __future__ import annotations

import json
import socket
import subprocess
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from world.access import RadioAccess, generate_access
from world.recorder import load_recording

pytestmark = pytest.mark.integration

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PY = sys.executable


class Run:
    """The processes of one run; every one is ended when the test ends."""

    def __init__(self, folder: Path, platform: str, agents: list[str]) -> None:
        port = _free_port()
        self.endpoint = f"tcp/127.0.0.1:{port}"
        self.platform = platform
        self.access: RadioAccess = generate_access(folder, platform, agents, listen=self.endpoint)
        self.processes: list[subprocess.Popen[str]] = []

    def start(self, argv: list[str], user: str | None = None) -> subprocess.Popen[str]:
        env = self.access.child_env(user) if user is not None else None
        process = subprocess.Popen(
            argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT
        )
        self.processes.append(process)
        return process

    def router(self) -> None:
        router = self.start(
            [
                PY,
                "-m",
                "agentrt.cli",
                "router",
                "--listen",
                self.endpoint,
                "--config",
                str(self.access.router_config),
            ]  # fmt: skip
        )
        assert "listening" in _line(router)

    def world(self, scenario: Path, *extra: str) -> subprocess.Popen[str]:
        world = self.start(
            [
                PY,
                "-m",
                "agentrt.cli",
                "world",
                "--scenario",
                str(scenario),
                "--platform",
                self.platform,
                "--connect",
                self.endpoint,
                "--mode",
                "client",
                "--user",
                "world",
                *extra,
            ],  # fmt: skip
            user="world",
        )
        assert _line(world) == f"world: live on platform {self.platform!r}"
        return world

    def close(self) -> None:
        for process in reversed(self.processes):
            if process.poll() is None:
                assert process.stdin is not None
                process.stdin.close()
                process.terminate()
            try:
                process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
            for stream in (process.stdin, process.stdout):
                if stream is not None and not stream.closed:
                    stream.close()


MakeRun = Callable[[str, list[str]], Run]


@pytest.fixture
def make_run(tmp_path: Path) -> Iterator[MakeRun]:
    """Make runs (platform, agents); every process they started ends with the test."""
    runs: list[Run] = []

    def make(platform: str, agents: list[str]) -> Run:
        run = Run(tmp_path / platform, platform, agents)
        runs.append(run)
        return run

    try:
        yield make
    finally:
        for run in runs:
            run.close()


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def _line(process: subprocess.Popen[str]) -> str:
    assert process.stdout is not None
    line = process.stdout.readline()
    assert line, f"process {process.args!r} ended early with {process.wait()}"
    return line.strip()


HOSTILE_WORLD = """
[world]
dt = 0.02
max_time = 600
[arena]
width = 400
height = 400
[[agents]]
name = "victim"
position = [100, 100]
comm_radius = 200
[[agents]]
name = "hostile"
position = [200, 100]
comm_radius = 200
"""


def test_hostile_agent_cannot_bypass_the_radio_gate(make_run: MakeRun, tmp_path: Path) -> None:
    run = make_run("gate", ["victim", "hostile"])
    run.router()
    scenario = tmp_path / "gate.world.toml"
    scenario.write_text(HOSTILE_WORLD)
    run.world(scenario, "--speed", "1")
    peers = str(HERE / "radio_peers.py")
    victim = run.start([PY, peers, "victim", run.platform, run.endpoint], user="victim")
    assert _line(victim) == "ready"
    hostile = run.start([PY, peers, "hostile", run.platform, run.endpoint], user="hostile")
    assert hostile.wait(timeout=60) == 0 and victim.wait(timeout=60) == 0
    assert victim.stdout is not None and hostile.stdout is not None
    # The forged direct put never arrived; the relayed message did, then the reply.
    assert victim.stdout.read().splitlines() == ["acl hostile hello"]
    assert hostile.stdout.read().splitlines() == ["reply bye", "spied 0"]


RANGE_WORLD = """
[world]
dt = 0.02
max_time = 600
[arena]
width = 400
height = 500
[[agents]]
name = "listener"
position = [100, 100]
comm_radius = 200
[[agents]]
name = "walker"
position = [100, 420]
comm_radius = 200
max_speed = 100
max_force = 500
"""


def test_out_of_range_messages_never_arrive_in_range_ones_do(
    make_run: MakeRun, tmp_path: Path
) -> None:
    run = make_run("range", ["listener", "walker"])
    run.router()
    scenario = tmp_path / "range.world.toml"
    scenario.write_text(RANGE_WORLD)
    record = tmp_path / "range.jsonl"
    world = run.world(scenario, "--speed", "4", "--record", str(record))
    agents = {}
    for name, cls in (("listener", "range_agents:Listener"), ("walker", "range_agents:Walker")):
        spec = json.dumps([{"name": name, "class": cls, "args": {}}])
        agents[name] = run.start(
            [
                PY,
                "-m",
                "agentrt.boot.process",
                "--exit-with-parent",
                "--path",
                str(HERE),
                "--platform",
                run.platform,
                "--connect",
                run.endpoint,
                "--mode",
                "client",
                "--user",
                name,
                "--radio",
                "--agents",
                spec,
            ],  # fmt: skip
            user=name,
        )
    listener = agents["listener"]
    assert listener.wait(timeout=90) == 0
    assert listener.stdout is not None
    heard = [line for line in listener.stdout.read().splitlines() if line.startswith("heard")]
    assert heard == ["heard near"]
    assert world.stdin is not None
    world.stdin.close()  # the parent is gone: the world stops and writes its record
    assert world.wait(timeout=30) == 4
    outcomes = [(m.sender, m.receiver, m.outcome.value) for m in load_recording(record).messages]
    assert ("walker", "listener", "out_of_range") == outcomes[0]
    assert ("walker", "listener", "delivered") in outcomes


def test_demo_completes_across_processes(make_run: MakeRun, tmp_path: Path) -> None:
    run = make_run("commrec", ["commAgent", "recAgent"])
    run.router()
    gif = tmp_path / "commrec.gif"
    world = run.world(
        ROOT / "scenarios" / "commrec.world.toml", "--speed", "4", "--render", str(gif)
    )
    for name, cls in (("commAgent", "commrec:CommAgent"), ("recAgent", "commrec:RecAgent")):
        spec = json.dumps([{"name": name, "class": cls, "args": {}}])
        run.start(
            [
                PY,
                "-m",
                "agentrt.boot.process",
                "--exit-with-parent",
                "--path",
                str(ROOT / "scenarios"),
                "--platform",
                run.platform,
                "--connect",
                run.endpoint,
                "--mode",
                "client",
                "--user",
                name,
                "--radio",
                "--agents",
                spec,
            ],  # fmt: skip
            user=name,
        )
    assert world.wait(timeout=90) == 0
    assert world.stdout is not None
    lines = world.stdout.read().splitlines()
    assert lines[0].startswith("world: goal met after")
    assert "world: messages: 3 delivered" in lines
    recording = load_recording(tmp_path / "commrec.jsonl")
    last = recording.frames[-1]
    target = last.object_positions[last.objects.index("destination")]
    for name in ("commAgent", "recAgent"):
        x, y = last.positions[last.index(name)]
        assert ((x - target[0]) ** 2 + (y - target[1]) ** 2) ** 0.5 <= 40.0
    assert [m.performative for m in recording.messages] == ["cfp", "propose", "accept-proposal"]
    assert gif.stat().st_size > 0


def test_readme_demo_command_runs_the_demo(tmp_path: Path) -> None:
    """``agentrt boot --agents scenarios/commrec.toml``: world and agents, GIF written."""
    boot = subprocess.Popen(
        [PY, "-m", "agentrt.cli", "boot", "--agents", str(ROOT / "scenarios" / "commrec.toml")],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        out, _ = boot.communicate(timeout=90)
    finally:
        if boot.poll() is None:
            boot.kill()
            boot.wait()
    assert boot.returncode == 0
    assert "world: goal met after" in out and "world exited with code 0" in out
    assert (tmp_path / "commrec.gif").stat().st_size > 0
    assert load_recording(tmp_path / "commrec.jsonl").summary["goal_met"] is True
