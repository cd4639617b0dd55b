"""ZenohTransport meets the core's transport contract: two sessions on loopback."""

from __future__ import annotations

from collections.abc import AsyncIterator

import pytest

from agentrt.transport.zenoh_transport import ZenohTransport
from tests.core.transport_contract import Pair, TransportContract


class TestZenohTransport(TransportContract):
    @pytest.fixture
    async def transports(self, endpoint: str) -> AsyncIterator[Pair]:
        left = ZenohTransport(listen=[endpoint], platform="p")
        right = ZenohTransport(listen=["tcp/127.0.0.1:0"], connect=[endpoint], platform="p")
        try:
            await left.open()
            await right.open()
            yield left, right
        finally:
            await right.aclose()
            await left.aclose()
