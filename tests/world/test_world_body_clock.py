"""The agent side: the body's commands and percepts, and the world clock."""

from __future__ import annotations

import asyncio

import pytest

from agentrt.clock import Clock
from world import Percept, decode_action, encode_percept
from world.actions import Ready, decode_command
from world.body import Body
from world.clock import WorldClock


def _percept(step: int, agent: str = "a", events: tuple[str, ...] = ()) -> bytes:
    return encode_percept(
        Percept(agent, step, step * 0.1, (1.0, 2.0), (0.0, 0.0), 0.0, events=events)
    )


async def test_body_sends_commands_in_order_and_hands_out_newer_percepts() -> None:
    sent: list[bytes] = []
    body = Body("a", sent.append)
    body.move_to((3, 4))
    body.set_velocity((1, 0))
    body.stop()
    body.act("pick_up", "victim")
    assert [decode_action(p) for p in sent] == [
        decode_action(b'{"type": "move_to", "target": [3, 4]}'),
        decode_action(b'{"type": "set_velocity", "velocity": [1, 0]}'),
        decode_action(b'{"type": "stop"}'),
        decode_action(b'{"type": "act", "name": "pick_up", "target": "victim"}'),
    ]
    waiting = asyncio.ensure_future(body.perceive())
    await asyncio.sleep(0)
    assert not waiting.done()
    body.on_percept(_percept(5))
    assert (await waiting).step == 5
    body.on_percept(_percept(3))  # older: ignored
    body.on_percept(b"garbage")  # malformed: logged, ignored
    body.on_percept(_percept(9, agent="someone-else"))  # not ours: ignored
    assert body.latest is not None and body.latest.step == 5 and body.percepts == 1
    body.on_percept(_percept(7, events=("sensor_begin marker",)))
    assert (await body.perceive()).step == 7
    assert await body.wait_event(lambda e: e.startswith("sensor_begin")) == "sensor_begin marker"


async def test_sync_body_says_ready_before_waiting_again() -> None:
    sent: list[bytes] = []
    body = Body("a", sent.append, sync=True)
    body.on_percept(_percept(4))
    assert (await body.perceive()).step == 4
    assert sent == []
    waiting = asyncio.ensure_future(body.perceive())
    await asyncio.sleep(0)
    assert [decode_command(p) for p in sent] == [Ready(4)]
    body.on_percept(_percept(6))
    assert (await waiting).step == 6


async def test_world_clock_follows_world_time() -> None:
    clock = WorldClock()
    assert isinstance(clock, Clock)
    woken: list[tuple[str, float]] = []

    async def sleeper(name: str, delay: float) -> None:
        await clock.sleep(delay)
        woken.append((name, clock.now()))

    tasks = [asyncio.ensure_future(sleeper(n, d)) for n, d in (("late", 0.5), ("early", 0.2))]
    cancelled = asyncio.ensure_future(clock.sleep(0.3))
    await asyncio.sleep(0)
    assert clock.pending_timers == 3
    cancelled.cancel()
    with pytest.raises(asyncio.CancelledError):
        await cancelled
    clock.advance_to(0.25)
    clock.advance_to(0.1)  # time never goes back
    await asyncio.sleep(0)
    assert woken == [("early", 0.25)] and clock.now() == 0.25
    clock.advance_to(0.6)
    await asyncio.gather(*tasks)
    assert woken == [("early", 0.25), ("late", 0.6)]
    assert clock.pending_timers == 0
