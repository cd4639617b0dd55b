"""The in-memory transport meets the transport contract."""

from __future__ import annotations

from collections.abc import AsyncIterator

import pytest

from agentrt.transport import InMemoryTransport
from tests.core.transport_contract import Pair, TransportContract


class TestInMemoryTransport(TransportContract):
    @pytest.fixture
    async def transports(self) -> AsyncIterator[Pair]:
        transport = InMemoryTransport()
        yield transport, transport
        await transport.aclose()
