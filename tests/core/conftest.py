"""Runtime tests run on a virtual clock with autojump: exact times, no sleeping."""

from __future__ import annotations

import asyncio
from collections.abc import AsyncIterator

import pytest

from agentrt import Container, VirtualClock


@pytest.fixture
def clock() -> VirtualClock:
    return VirtualClock(autojump=True)


@pytest.fixture
async def container(clock: VirtualClock) -> AsyncIterator[Container]:
    asyncio.get_running_loop().set_debug(True)
    async with Container(platform="test", clock=clock) as c:
        yield c
