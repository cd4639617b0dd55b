"""``agentrt boot`` with real processes: start, live in the AMS, restart, stop cleanly."""

from __future__ import annotations

import asyncio
import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from agentrt.boot.config import load_boot_config
from agentrt.boot.radio import radio_plan
from agentrt.boot.run import process_specs
from agentrt.boot.supervisor import ProcessSpec, Supervisor
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_link import ZenohLink
from world.access import PASSWORD_ENV

from .conftest import PLATFORM, Processes, free_endpoint, run_cli

pytestmark = pytest.mark.integration

BOOT = """
[platform]
name = "{platform}"
listen = ["{endpoint}"]

[[agents]]
name = "solo"
class = "itagents:EchoAgent"
args = {{ greeting = "solo " }}

[[agents]]
name = "twin-a"
class = "itagents:EchoAgent"
process = "twins"

[[agents]]
name = "twin-b"
class = "itagents:EchoAgent"
process = "twins"

[[agents]]
name = "flaky"
class = "itagents:FlakyAgent"
args = {{ marker = "{marker}" }}
restart = "on-failure"
max_restarts = 2
"""


def start_boot(folder: Path, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "agentrt.cli", "boot", *args],
        cwd=folder,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


async def read_until(boot: subprocess.Popen[str], prefix: str) -> list[str]:
    """Read boot's stdout lines until one starts with ``prefix`` (or boot ends)."""
    assert boot.stdout is not None
    lines: list[str] = []
    while True:
        line = await asyncio.to_thread(boot.stdout.readline)
        if not line:
            raise AssertionError(f"boot ended before {prefix!r}: {lines}")
        lines.append(line.rstrip("\n"))
        if line.startswith(prefix):
            return lines


def gone(pid: int) -> bool:
    return not Path(f"/proc/{pid}").exists()


def parent(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[1])


@pytest.mark.parametrize("launcher", [True, False], ids=["launcher", "exec"])
async def test_boot_starts_restarts_and_stops_on_sigterm_leaving_no_process(
    processes: Processes, launcher: bool
) -> None:
    endpoint = free_endpoint()
    marker = processes.folder / "flaky.marker"
    toml = processes.folder / "boot.toml"
    text = BOOT.format(platform=PLATFORM, endpoint=endpoint, marker=marker)
    if not launcher:
        text = text.replace("[[agents]]", "launcher = false\n\n[[agents]]", 1)
    toml.write_text(text)
    boot = start_boot(processes.folder, "--agents", str(toml))
    try:
        lines = await read_until(boot, "all 4 agents live")
        assert "restarting 'flaky' (1 of 2)" in lines
        ps = await run_cli(
            processes.folder,
            ["ps", "--format", "json", "--platform", PLATFORM, "--connect", endpoint],
        )
        rows = {
            json.loads(line)["aid"].split("@")[0]: json.loads(line)
            for line in ps.stdout.splitlines()
        }
        assert set(rows) == {"solo", "twin-a", "twin-b", "flaky"}
        assert rows["twin-a"]["pid"] == rows["twin-b"]["pid"]
        pids = {row["pid"] for row in rows.values()}
        assert len(pids) == 3 and boot.pid not in pids
        # Forked by boot's launcher (a child of boot), or started by boot itself.
        parents = {parent(pid) for pid in pids}
        assert len(parents) == 1
        assert (parents != {boot.pid}) is launcher
        assert parent(parents.pop()) == boot.pid or not launcher

        reply = await run_cli(
            processes.folder,
            [
                "send",
                "--to",
                "solo",
                "--content",
                "hi",
                "--wait-reply",
                "10",
                "--platform",
                PLATFORM,
                "--connect",
                endpoint,
            ],
        )
        assert reply.returncode == 0 and "solo hi" in reply.stdout

        boot.send_signal(signal.SIGTERM)
        code = await asyncio.to_thread(boot.wait, 30)
        assert code == 0
        assert all(gone(pid) for pid in pids)
    finally:
        if boot.poll() is None:
            boot.kill()
            boot.wait()
        assert boot.stdout is not None and boot.stderr is not None
        boot.stdout.close()
        boot.stderr.close()


async def test_boot_duration_counts_from_all_agents_live_and_ends_with_exit_code_0(
    processes: Processes,
) -> None:
    """``--duration`` is run time after all agents are live: a slow start never cuts it."""
    toml = processes.folder / "short.toml"
    toml.write_text(
        f'[platform]\nname = "{PLATFORM}"\nlisten = ["{free_endpoint()}"]\n'
        '[[agents]]\nname = "a"\nclass = "itagents:EchoAgent"\n'
    )
    boot = start_boot(processes.folder, "--agents", str(toml), "--duration", "0.5")
    out, _ = await asyncio.to_thread(boot.communicate, None, 60)
    assert boot.returncode == 0
    lines = out.splitlines()
    assert lines[0].startswith("all 1 agents live")
    assert lines[1] == "stopping: --duration 0.5 s since all agents were live"


async def test_a_bad_boot_file_exits_2_naming_file_key_and_reason(processes: Processes) -> None:
    toml = processes.folder / "bad.toml"
    toml.write_text('[platform]\nname = "x"\n[[agents]]\nname = "a"\nclass = "no-colon"\n')
    boot = start_boot(processes.folder, "--agents", str(toml))
    out, _ = await asyncio.to_thread(boot.communicate, None, 60)
    assert boot.returncode == 2
    assert f"{toml}: agents[0].class: Value error, expected MODULE:CLASS" in out


def test_a_world_table_runs_world_and_agents_as_clients_of_the_runs_router(
    tmp_path: Path,
) -> None:
    toml = tmp_path / "w.toml"
    toml.write_text(
        '[platform]\nname = "w"\n[world]\nscenario = "w.world.toml"\nspeed = 2.0\n'
        '[[agents]]\nname = "a"\nclass = "m:A"\n'
    )
    plan = radio_plan(load_boot_config(toml), ("tcp/0.0.0.0:7447",), tmp_path / "run")
    client = ("--connect", "tcp/127.0.0.1:7447", "--mode", "client")
    assert plan.world.argv[1:] == (
        "-m",
        "agentrt.cli",
        "world",
        "--scenario",
        str(tmp_path.resolve() / "w.world.toml"),
        "--speed",
        "2.0",
        "--platform",
        "w",
        *client,
        "--user",
        "world",
    )
    assert plan.world.agents == ("world",)
    [agent] = plan.agents
    assert "--radio" in agent.argv and "--listen" not in agent.argv
    assert agent.argv[agent.argv.index("--user") + 1] == "a"
    passwords = plan.access.passwords
    assert agent.env is not None and agent.env[PASSWORD_ENV] == passwords["a"]
    assert plan.world.env is not None and plan.world.env[PASSWORD_ENV] == passwords["world"]
    assert not any(password in arg for password in passwords.values() for arg in agent.argv)
    assert plan.router_argv()[-4:] == (
        "--listen",
        "tcp/0.0.0.0:7447",
        "--config",
        str(tmp_path / "run" / "router.json5"),
    )
    admin = plan.admin_settings()
    assert (admin.mode, admin.user, admin.password) == ("client", "admin", passwords["admin"])


async def test_the_run_ends_with_the_worlds_exit_code(processes: Processes) -> None:
    endpoint = free_endpoint()
    link = await ZenohLink.open(ZenohSettings(listen=(endpoint,)), PLATFORM)
    base = [
        sys.executable,
        "-m",
        "agentrt.cli",
        "agent",
        "--path",
        str(processes.folder),
        "--platform",
        PLATFORM,
        "--connect",
        endpoint,
        "--listen",
        "tcp/127.0.0.1:0",
    ]
    world = ProcessSpec(
        "world",
        (
            *base,
            "--class",
            "itagents:WorldStandIn",
            "--name",
            "world",
            "--args",
            '{"agent": "a", "code": 3}',
        ),
        ("world",),
    )
    agent = ProcessSpec("a", (*base, "--class", "itagents:EchoAgent", "--name", "a"), ("a",))
    said: list[str] = []
    try:
        code = await Supervisor(link, say=said.append).run([agent], asyncio.Event(), world=world)
    finally:
        link.close()
    assert code == 3
    assert said[0] == f"world live on platform {PLATFORM!r}"
    assert said[-1] == "world exited with code 3"


@pytest.mark.parametrize(
    ("topology", "zenoh_args"),
    [
        ("router", ("--connect", "tcp/127.0.0.1:7447", "--mode", "client")),
        ("mesh", ("--connect", "tcp/127.0.0.1:7447", "--listen", "tcp/0.0.0.0:0")),
    ],
)
def test_agents_are_clients_of_boots_router_or_peers_of_a_mesh(
    tmp_path: Path, topology: str, zenoh_args: tuple[str, ...]
) -> None:
    toml = tmp_path / "t.toml"
    toml.write_text(
        f'[platform]\nname = "t"\ntopology = "{topology}"\n[[agents]]\nname = "a"\nclass = "m:A"\n'
    )
    [agent] = process_specs(load_boot_config(toml), ("tcp/0.0.0.0:7447",))
    start = agent.argv.index("--connect")
    assert agent.argv[start - 2 : start + len(zenoh_args)] == ("--platform", "t", *zenoh_args)
    assert "--radio" not in agent.argv
