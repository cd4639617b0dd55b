"""The fastest installed event loop is used, and the choice can be forced."""

from __future__ import annotations

import asyncio
from importlib.util import find_spec

import pytest

from agentrt.transport import event_loop
from agentrt.transport.event_loop import loop_kind, run

UVLOOP = find_spec("uvloop") is not None


async def _loop_module() -> str:
    return type(asyncio.get_running_loop()).__module__


def test_the_standard_loop_can_be_forced() -> None:
    assert loop_kind({"AGENTRT_LOOP": "asyncio"}) == "asyncio"
    assert run(_loop_module(), "asyncio").startswith("asyncio")


def test_uvloop_is_used_exactly_when_installed() -> None:
    assert loop_kind({}) == ("uvloop" if UVLOOP else "asyncio")
    assert run(_loop_module()).startswith("uvloop" if UVLOOP else "asyncio")


def test_without_uvloop_the_standard_loop_runs_and_asking_for_uvloop_names_the_fix(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(event_loop, "find_spec", lambda name: None)  # as if not installed
    assert loop_kind({}) == "asyncio"
    assert run(_loop_module()).startswith("asyncio")
    with pytest.raises(ValueError, match="pip install uvloop"):
        loop_kind({"AGENTRT_LOOP": "uvloop"})


def test_an_unknown_loop_name_is_refused_with_the_variable() -> None:
    with pytest.raises(
        ValueError, match="AGENTRT_LOOP: expected 'uvloop' or 'asyncio', got 'tokio'"
    ):
        loop_kind({"AGENTRT_LOOP": "tokio"})


def test_run_returns_the_result_and_closes_its_loop() -> None:
    loops: list[asyncio.AbstractEventLoop] = []

    async def main() -> int:
        loops.append(asyncio.get_running_loop())
        return 42

    assert run(main(), "asyncio") == 42
    assert loops[0].is_closed()
    assert event_loop.LOOP_ENV == "AGENTRT_LOOP"
