"""Protocol tests run in one container on a virtual clock with autojump: exact times."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator
from datetime import UTC, datetime

import pytest

from agentrt import Container, VirtualClock
from agentrt.protocols import TimeBase

EPOCH = datetime(2026, 12, 13, 12, 0, tzinfo=UTC)


@pytest.fixture
def clock() -> VirtualClock:
    return VirtualClock(autojump=True)


@pytest.fixture
def time_base() -> TimeBase:
    """Clock time 0 is EPOCH, so reply_by values in tests are exact."""
    return TimeBase(EPOCH, 0.0)


@pytest.fixture
async def container(clock: VirtualClock) -> AsyncIterator[Container]:
    asyncio.get_running_loop().set_debug(True)
    async with Container(platform="test", clock=clock) as c:
        yield c
