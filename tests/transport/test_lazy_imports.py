"""Importing agentrt costs only what is used: zenoh and the heavy libraries load on demand."""

from __future__ import annotations

import subprocess
import sys

import pytest

import agentrt.transport
from agentrt.transport.zenoh_transport import ZenohTransport

HEAVY = ("zenoh", "numpy", "pymunk", "PIL", "pydantic")


def _modules_after(statement: str) -> set[str]:
    """The top-level modules a fresh interpreter holds after running ``statement``."""
    code = f"import sys\n{statement}\nprint(' '.join(sorted(sys.modules)))"
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True, timeout=60
    )
    return set(out.stdout.split())


@pytest.mark.parametrize(
    "statement",
    [
        "import agentrt",
        "from agentrt import Agent, Container, CyclicBehaviour, ACLMessage",
        "from agentrt.transport import InMemoryTransport, Service",
        "import agentrt.cli.platform_cmd",
    ],
)
def test_the_core_imports_no_heavy_library(statement: str) -> None:
    loaded = _modules_after(statement)
    assert loaded.isdisjoint(HEAVY), sorted(loaded.intersection(HEAVY))


def test_an_agent_process_imports_zenoh_but_no_world_or_config_library() -> None:
    loaded = _modules_after("import agentrt.boot.process")
    assert "zenoh" in loaded
    assert loaded.isdisjoint(HEAVY[1:]), sorted(loaded.intersection(HEAVY[1:]))


def test_zenoh_transport_is_exported_lazily_by_the_transport_package() -> None:
    assert agentrt.transport.ZenohTransport is ZenohTransport
    assert "ZenohTransport" in agentrt.transport.__all__
    assert "agentrt.transport.zenoh_transport" in _modules_after(
        "from agentrt.transport import ZenohTransport"
    )


def test_an_unknown_name_is_still_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="NoSuchThing"):
        _ = agentrt.transport.NoSuchThing
    with pytest.raises(AttributeError, match="NoSuchThing"):
        _ = agentrt.NoSuchThing
