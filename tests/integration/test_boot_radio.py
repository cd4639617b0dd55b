"""``agentrt boot`` with a ``[world]`` table keeps the radio gate, for real.

Boot starts the run's router (per-process usrpwd credentials and access rules),
the world and each agent as clients of it. A hostile agent listed in the boot
file tries to put on another agent's inbox and to subscribe to it: both fail,
while the exchange through the world works. No sleeps: the test reads lines.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from agentrt.boot.config import BootConfigError, load_boot_config

from .conftest import free_endpoint

pytestmark = pytest.mark.integration

HERE = Path(__file__).parent

WORLD = """
[world]
dt = 0.02
max_time = 600
sensor_rate = 2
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

BOOT = """
[platform]
name = "gate"
listen = ["{endpoint}"]
[world]
scenario = "gate.world.toml"
speed = 1
[[agents]]
name = "victim"
class = "radio_agents:Victim"
[[agents]]
name = "hostile"
class = "radio_agents:Hostile"
args = {{ victim = "victim", router = "{endpoint}" }}
"""


def children(pid: int) -> list[int]:
    """The live child processes of ``pid``, from /proc."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def test_a_hostile_agent_in_a_booted_run_cannot_bypass_the_radio_gate(
    tmp_path: Path,
) -> None:
    endpoint = free_endpoint()
    shutil.copy(HERE / "radio_agents.py", tmp_path / "radio_agents.py")
    (tmp_path / "gate.world.toml").write_text(WORLD)
    toml = tmp_path / "gate.toml"
    toml.write_text(BOOT.format(endpoint=endpoint))
    runs = tmp_path / "runs"
    runs.mkdir()
    boot = subprocess.Popen(
        [sys.executable, "-m", "agentrt.cli", "boot", "--agents", str(toml)],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "TMPDIR": str(runs)},
    )
    assert boot.stdout is not None
    lines: list[str] = []
    try:
        while not lines or not lines[-1].startswith("hostile got"):
            line = boot.stdout.readline()
            assert line, f"boot ended early: {lines}"
            lines.append(line.rstrip("\n"))
        run_folders = list(runs.iterdir())
        assert [p.name.startswith("agentrt-run-") for p in run_folders] == [True]
        assert {p.name for p in run_folders[0].iterdir()} == {"credentials.txt", "router.json5"}
        pids = children(boot.pid)
        assert len(pids) == 4  # router, world, victim, hostile
        boot.send_signal(signal.SIGTERM)
        assert boot.wait(60) == 0
    finally:
        if boot.poll() is None:
            boot.kill()
            boot.wait()
        boot.stdout.close()
    # The world's own "world: live" line shares the pipe and may be interleaved.
    assert any(line.endswith("world live on platform 'gate'") for line in lines)
    assert any(line.startswith("all 2 agents live") for line in lines)
    heard = [line for line in lines if line.startswith("victim heard")]
    assert heard == ["victim heard hostile hello"]  # the forged put never arrived
    assert lines[-1] == "hostile got bye, spied 0"  # the spy heard nothing
    assert not any(Path(f"/proc/{pid}").exists() for pid in pids)
    assert list(runs.iterdir()) == []  # the credentials went with the run


@pytest.mark.parametrize(
    ("extra", "reason"),
    [
        ('process = "shared"\n', "remove 'process' from: a"),
        ("", "platform.connect and platform.mode are not supported"),
    ],
)
def test_a_world_run_refuses_shared_processes_and_foreign_routers(
    tmp_path: Path, extra: str, reason: str
) -> None:
    connect = "" if extra else 'connect = ["tcp/127.0.0.1:1"]\n'
    toml = tmp_path / "w.toml"
    toml.write_text(
        f'[platform]\nname = "w"\n{connect}[world]\nscenario = "w.world.toml"\n'
        f'[[agents]]\nname = "a"\nclass = "m:A"\n{extra}'
    )
    with pytest.raises(BootConfigError, match=reason) as caught:
        load_boot_config(toml)
    assert str(caught.value).startswith(f"{toml}: ")


def test_a_world_run_whose_router_cannot_listen_exits_1_saying_why(tmp_path: Path) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        endpoint = f"tcp/127.0.0.1:{taken.getsockname()[1]}"
        (tmp_path / "gate.world.toml").write_text(WORLD)
        toml = tmp_path / "gate.toml"
        toml.write_text(BOOT.format(endpoint=endpoint))
        boot = subprocess.run(
            [sys.executable, "-m", "agentrt.cli", "boot", "--agents", str(toml)],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
    assert boot.returncode == 1
    assert "agentrt boot: the run's zenoh router exited with code 1 before listening" in boot.stdout
    assert "Address already in use" in boot.stderr
