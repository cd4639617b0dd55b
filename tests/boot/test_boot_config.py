"""Boot files validate, group agents into processes and report errors with file and key."""

from __future__ import annotations

from pathlib import Path

import pytest

from agentrt.boot.config import BootConfigError, RestartPolicy, load_boot_config

GOOD = """
[platform]
name = "demo"
listen = ["tcp/127.0.0.1:7447"]

[[agents]]
name = "a"
class = "mymodule:EchoAgent"
args = { greeting = "hi" }
process = "g"
restart = "on-failure"

[[agents]]
name = "b"
class = "mymodule:EchoAgent"
process = "g"

[[agents]]
name = "c"
class = "pkg.mod:Cls"
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "boot.toml"
    path.write_text(text)
    return path


def test_a_good_file_loads_with_defaults_groups_and_resolved_paths(tmp_path: Path) -> None:
    config = load_boot_config(write(tmp_path, GOOD))
    assert config.platform.name == "demo"
    assert [a.name for a in config.agents] == ["a", "b", "c"]
    assert config.agents[0].args == {"greeting": "hi"}
    assert config.agents[0].restart is RestartPolicy.ON_FAILURE
    assert config.agents[1].restart is RestartPolicy.NEVER
    assert {k: [a.name for a in v] for k, v in config.process_groups().items()} == {
        "g": ["a", "b"],
        "c": ["c"],
    }
    assert config.world is None
    assert config.platform.topology == "router"
    assert config.platform.settings().mode == "router"
    assert config.platform.launcher is True


WORLD = """
[platform]
name = "demo"

[world]
scenario = "demo.world.toml"
seed = 7

[[agents]]
name = "a"
class = "mymodule:EchoAgent"
"""


def test_a_world_table_resolves_its_scenario_and_gives_the_world_options(
    tmp_path: Path,
) -> None:
    config = load_boot_config(write(tmp_path, WORLD))
    assert config.world is not None
    assert config.world.scenario == tmp_path.resolve() / "demo.world.toml"
    assert config.world.command_options() == [
        "--scenario",
        str(tmp_path.resolve() / "demo.world.toml"),
        "--seed",
        "7",
    ]
    path = write(tmp_path, WORLD.replace("seed = 7", 'seed = 7\ncolour = "red"'))
    with pytest.raises(BootConfigError, match="world.colour: Extra inputs are not permitted"):
        load_boot_config(path)


def test_topology_router_is_the_default_and_mesh_allows_other_modes(tmp_path: Path) -> None:
    mesh = load_boot_config(
        write(tmp_path, GOOD.replace('name = "demo"', 'name = "demo"\ntopology = "mesh"', 1))
    )
    assert (mesh.platform.topology, mesh.platform.settings().mode) == ("mesh", "peer")
    path = write(tmp_path, GOOD.replace('name = "demo"', 'name = "demo"\nmode = "client"', 1))
    with pytest.raises(BootConfigError) as caught:
        load_boot_config(path)
    assert f"{path}: platform: Value error, mode 'client' needs topology = \"mesh\"" in str(
        caught.value
    )


@pytest.mark.parametrize(
    ("change", "expected"),
    [
        (
            ('class = "pkg.mod:Cls"', 'class = "nocolon"'),
            "agents[2].class: Value error, expected MODULE:CLASS",
        ),
        (('name = "c"', 'name = "c/d"'), "agents[2].name: Value error, invalid agent name 'c/d'"),
        (
            ('name = "c"', 'name = "a"'),
            "agents: Value error, agent names must be unique; repeated: a",
        ),
        (('restart = "on-failure"', 'restart = "always"'), "agents[0].restart: Input should be"),
        (('name = "demo"', ""), "platform.name: Field required"),
        (('name = "demo"', 'name = "demo"\nlauncher = 3'), "platform.launcher: Input should be"),
    ],
)
def test_errors_name_file_key_and_reason(
    tmp_path: Path, change: tuple[str, str], expected: str
) -> None:
    path = write(tmp_path, GOOD.replace(*change, 1))
    with pytest.raises(BootConfigError) as caught:
        load_boot_config(path)
    assert f"{path}: {expected}" in str(caught.value)


def test_toml_syntax_errors_give_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, GOOD.replace('name = "demo"', 'name = "demo'))
    with pytest.raises(BootConfigError, match=r"boot.toml: invalid TOML: .*line 3"):
        load_boot_config(path)


def test_a_missing_file_is_reported(tmp_path: Path) -> None:
    with pytest.raises(BootConfigError, match="nope.toml: cannot read"):
        load_boot_config(tmp_path / "nope.toml")


async def test_wait_first_returns_on_the_first_and_cancels_the_rest() -> None:
    import asyncio

    from agentrt.boot.stopping import wait_first

    never = asyncio.Event()
    soon = asyncio.Event()
    soon.set()
    await wait_first(never.wait(), soon.wait())
    with pytest.raises(KeyError):
        await wait_first(never.wait(), _raise_key_error())


async def _raise_key_error() -> None:
    raise KeyError("boom")
