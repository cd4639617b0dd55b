"""The paper's exchange between two agent processes over real zenoh on loopback."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from agentrt.acl.aid import AID
from tests.integration.conftest import PLATFORM, Hub, Processes, free_endpoint, tester

pytestmark = pytest.mark.integration

POLICE = Path(__file__).parents[2] / "scenarios" / "police.ttaems"
__all__ = ["tester"]  # the fixture, re-used from the integration tests


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
def processes(tmp_path: Path, endpoint: str) -> Iterator[Processes]:
    shutil.copy(POLICE, tmp_path / "police.ttaems")
    procs = Processes(tmp_path, endpoint)
    try:
        yield procs
    finally:
        procs.cleanup()


def police(processes: Processes, name: str, **args: object) -> None:
    arguments = {"file": str(processes.folder / "police.ttaems"), **args}
    arguments["report_to"] = f"tester@{PLATFORM}"
    processes.agentrt(
        "agent",
        "--class",
        "scheduler.agents:CoordinatingAgent",
        "--name",
        name,
        "--args",
        json.dumps(arguments),
        *processes.zenoh_args(),
    )


async def test_police_a_and_b_agree_on_the_help_across_processes(
    processes: Processes, tester: Hub
) -> None:
    police(processes, "Police-B", criteria="quality=0.5")
    police(processes, "Police-A", criteria="quality=0.5,duration=0.4,cost=0.1", request=True)
    reports: dict[AID, dict[str, object]] = {}
    while len(reports) < 2:
        message = await tester.inbox.get()
        assert message.sender is not None
        reports[message.sender] = json.loads(str(message.content))
    a = reports[AID("Police-A", PLATFORM)]
    b = reports[AID("Police-B", PLATFORM)]
    assert a["verdicts"] == ["accept"]
    assert a["commitments"] == b["commitments"] == [["Help-Remove-Blockage-Team", 1.0, 6.0]]
    assert a["plan"] == [["Move-To-Blockage", 0.0, 1.0], ["Remove-Blockage-Team", 1.0, 6.0]]
    assert (a["finish_time"], a["quality"], a["cost"]) == (6.0, 11.0, 6.0)
    assert b["plan"] == [["Help-Remove-Blockage-Team", 1.0, 6.0], ["Patrol-North", 6.0, 10.0]]
