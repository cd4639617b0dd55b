"""Fixtures for zenoh transport tests: real sessions on loopback, scouting off."""

from __future__ import annotations

import socket
from collections.abc import AsyncIterator

import pytest

from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_link import ZenohLink


def free_endpoint() -> str:
    """A ``tcp/127.0.0.1:PORT`` endpoint whose port is free right now."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{sock.getsockname()[1]}"


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
async def link_pair(endpoint: str) -> AsyncIterator[tuple[ZenohLink, ZenohLink]]:
    """Two links on platform ``t``: the first listens on ``endpoint``, the second connects."""
    first = await ZenohLink.open(ZenohSettings(listen=(endpoint,)), "t")
    try:
        second = await ZenohLink.open(
            ZenohSettings(listen=("tcp/127.0.0.1:0",), connect=(endpoint,)), "t"
        )
        try:
            yield first, second
        finally:
            second.close()
    finally:
        first.close()
