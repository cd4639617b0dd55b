"""Robot Rescue: the recorded runs respect figure 2's enables, and the toolkit decides.

The one-process run is deterministic on a virtual clock; the boot run puts the
world and every agent in its own process, with radio routing by comm range.
"""

from __future__ import annotations

import asyncio
import re
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

import taems
from scenarios.rescue import CRITERIA, Ambulance, RescueAgent, RescueConfig, run
from scheduler import Verdict, coordination_requests, evaluate_request

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
# Agents write each line at once, but boot's own lines (print under
# PYTHONUNBUFFERED) may have another process's line between text and newline:
# a line is found at its end, wherever it starts.
ACT = re.compile(r"rescue: (\S+) at ([\d.]+) (\w+) (\S+) (ok|failed)$", re.MULTILINE)
DONE = re.compile(r"rescue: (\S+) (\S+) [\d.]+-[\d.]+ (ok|failed)$", re.MULTILINE)
QUALITY = re.compile(r"rescue: (\S+) quality achieved (\S+) by the methods finished", re.MULTILINE)
CIVILIANS = {"Civilian-1", "Civilian-2"}


def _acts(lines: str) -> list[tuple[str, float, str, str, bool]]:
    return [(a, float(t), act, obj, ok == "ok") for a, t, act, obj, ok in ACT.findall(lines)]


def _check_enables_order(acts: list[tuple[str, float, str, str, bool]]) -> None:
    """Every pickup comes after road B was cleared and the fire put out."""

    def when(action: str, target: str) -> float:
        (time,) = [t for _, t, a, o, ok in acts if a == action and o == target and ok]
        return time

    cleared = when("clear", "Road-B-Blockade")
    extinguished = when("extinguish", "Building-1-Fire")
    pickups = [(o, t) for agent, t, a, o, ok in acts if a == "pick_up" and ok]
    assert {o for o, _ in pickups} == CIVILIANS
    assert all(agent == "Ambulance" for agent, _, a, _, _ in acts if a == "pick_up")
    assert min(t for _, t in pickups) >= max(cleared, extinguished)
    # The world's answer to the drop that met the goal came back too.
    drops = {o for agent, _, a, o, ok in acts if a == "drop" and ok and agent == "Ambulance"}
    assert drops == CIVILIANS


def _summaries(lines: str) -> dict[str, tuple[float, list[str]]]:
    """Each agent's printed quality and the methods it printed as finished ok."""
    finished: dict[str, list[str]] = {}
    for agent, method, status in DONE.findall(lines):
        if status == "ok":
            finished.setdefault(agent, []).append(method)
    return {agent: (float(q), finished.get(agent, [])) for agent, q in QUALITY.findall(lines)}


Run = tuple[bool, list[RescueAgent], list[str]]


@pytest.fixture(scope="module")
def one_run() -> Run:
    """One single-process run, shared by the tests that only read it."""
    return asyncio.run(run(RescueConfig()))


def test_one_process_run_delivers_every_civilian_after_clear_and_extinguish(
    one_run: Run,
) -> None:
    goal, agents, lines = one_run
    text = "\n".join(lines)
    assert goal, text
    assert "world: goal met after" in text
    _check_enables_order(_acts(text))
    by_name = {agent.name: agent for agent in agents}
    ambulance = by_name["Ambulance"]
    assert [d.method for d in ambulance.done] == ["Pickup-Civilians", "Deliver-Civilians"]
    assert ambulance.achieved_quality() == 15.0  # q_seq_min(15, 20) with both enables met
    # Police-B discovered road A's blockade and made it a task of its own.
    police_b = by_name["Police-B"]
    assert "Clear-Road-A-Blockade" in police_b.planner.structure.index.nodes
    assert "Clear-Road-A-Blockade" in [d.method for d in police_b.done]
    # Durations came from travel: the first plans differ from the files' estimates.
    model = taems.load(SCENARIOS / "rescue-police-a.ttaems").index.methods
    planned = by_name["Police-A"].plans[0][0].index.methods
    assert planned["Clear-Road-B-Blockade"].duration != model["Clear-Road-B-Blockade"].duration


async def test_one_process_run_is_deterministic(one_run: Run) -> None:
    assert (await run(RescueConfig()))[2] == one_run[2]


def test_coordination_requests_are_what_the_toolkit_computes(one_run: Run) -> None:
    _, agents, _ = one_run
    by_name = {agent.name: agent for agent in agents}
    ambulance = by_name["Ambulance"]
    assert isinstance(ambulance, Ambulance)
    structure = ambulance.plans[0][0]
    expected = coordination_requests(structure, CRITERIA, agent="Ambulance", jointly=True)
    emitted = [exchange.request for exchange in ambulance.requester.exchanges]
    assert emitted == expected
    assert [r.to_agent for r in expected] == ["Police-A", "Fire-Brigade"]
    assert [r.task for r in expected] == ["Clear-Road-B-Blockade", "Extinguish-Building-1-Fire"]
    # Each enable alone is worth nothing to the ambulance: asking one at a time asks nothing.
    assert coordination_requests(structure, CRITERIA, agent="Ambulance") == []
    for request in expected:
        helper = by_name[request.to_agent]
        assert isinstance(helper, RescueAgent)
        file = {"Police-A": "rescue-police-a.ttaems", "Fire-Brigade": "rescue-fire.ttaems"}
        decision = evaluate_request(
            taems.load(SCENARIOS / file[request.to_agent]), CRITERIA, request
        )
        assert decision.verdict is Verdict.ACCEPT
        assert helper.responder.decisions == [Verdict.ACCEPT]
        assert request.commitment() in helper.planner.commitments
        assert any(c.task == request.task for c in ambulance.planner.commitments)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@pytest.mark.integration
def test_boot_run_across_processes_completes(tmp_path: Path, one_run: Run) -> None:
    """``agentrt boot --agents scenarios/rescue.toml``, on a port of its own, at speed 8.

    Every agent prints the quality it achieved, as in one process: the world's
    final percept carries the answer to the drop that met the goal, and each
    agent reports before its process is stopped.

    The GIF (and the recording that comes with it) is left out here: rendering
    takes longer than the run, and the world's tests cover the renderer.
    """
    for file in SCENARIOS.glob("rescue*"):
        if file.suffix in {".py", ".toml", ".ttaems"}:
            shutil.copy(file, tmp_path / file.name)
    # A loaded machine slows the agents, not the world's clock: give the run more
    # simulated time than the scenario's own budget so the test checks completion.
    world_file = tmp_path / "rescue.world.toml"
    world_text = world_file.read_text(encoding="utf-8")
    assert "max_time = 120" in world_text
    world_file.write_text(world_text.replace("max_time = 120", "max_time = 600"), encoding="utf-8")
    boot_file = tmp_path / "rescue.toml"
    text = boot_file.read_text(encoding="utf-8")
    text = text.replace(
        'name = "rescue"\n', f'name = "rescue"\nlisten = ["tcp/127.0.0.1:{_free_port()}"]\n'
    )
    text = text.replace("speed = 4", "speed = 8").replace('render = "rescue.gif"\n', "")
    boot_file.write_text(text, encoding="utf-8")
    boot = subprocess.Popen(
        [sys.executable, "-m", "agentrt.cli", "boot", "--agents", str(boot_file)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        out, _ = boot.communicate(timeout=120)
    finally:
        if boot.poll() is None:
            boot.kill()
            boot.wait()
    print(out)  # shown when the test fails
    assert boot.returncode == 0, out
    assert "world: goal met after" in out and "world exited with code 0" in out
    # Each agent achieved what it achieves in one process (the same methods, so
    # the same quality): the ambulance's delivery is finished, not cut short.
    _, agents, _ = one_run
    expected = {a.name: (a.achieved_quality(), [d.method for d in a.done]) for a in agents}
    assert expected["Ambulance"] == (15.0, ["Pickup-Civilians", "Deliver-Civilians"])
    assert _summaries(out) == expected, out
    assert "running when the run ended" not in out
    _check_enables_order(_acts(out))
    # The Fire-Brigade starts out of the ambulance's comm range: the first call
    # for proposals is dropped, the ambulance moves closer and asks again.
    assert re.search(r"world: messages: .*out_of_range", out), out
    assert "moving into comm range and asking again" in out
