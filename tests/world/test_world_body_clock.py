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


async def test_two_readers_each_get_every_percept_in_order() -> None:
    body = Body("a", lambda _: None)
    readers = {"first": body.reader(), "second": body.reader()}
    seen: dict[str, list[int]] = {name: [] for name in readers}

    async def consume(name: str) -> None:
        for _ in range(3):
            seen[name].append((await readers[name].next()).step)

    consumers = asyncio.gather(*(consume(name) for name in readers))
    for step in (1, 2, 3):
        await asyncio.sleep(0)  # one yield: both consumers are waiting on the body
        body.on_percept(_percept(step))
    await consumers
    assert seen == {"first": [1, 2, 3], "second": [1, 2, 3]}
    assert readers["first"].step == readers["second"].step == 3


async def test_slow_reader_skips_to_the_newest_and_never_goes_back() -> None:
    body = Body("a", lambda _: None)
    fast, slow = body.reader(), body.reader()
    body.on_percept(_percept(1))
    assert (await fast.next()).step == (await slow.next()).step == 1
    for step in (2, 3, 4):
        body.on_percept(_percept(step))
        assert (await fast.next()).step == step
    assert (await slow.next()).step == 4  # 2 and 3 are gone: latest wins
    body.on_percept(_percept(3))  # older than the latest: dropped
    waiting = asyncio.ensure_future(slow.next())
    await asyncio.sleep(0)
    assert not waiting.done()
    body.on_percept(_percept(5))
    assert (await waiting).step == 5
    late = body.reader()  # opened late: starts at the newest
    assert late.step == -1 and (await late.next()).step == 5


async def test_perceive_is_one_shared_reader_that_readers_do_not_disturb() -> None:
    body = Body("a", lambda _: None)
    reader = body.reader()
    body.on_percept(_percept(1))
    assert (await reader.next()).step == 1
    assert (await body.perceive()).step == 1  # the reader took nothing from perceive()
    body.on_percept(_percept(2))
    assert (await body.perceive()).step == 2
    assert (await reader.next()).step == 2
    # Two callers of perceive() share its cursor: each percept goes to one of them.
    callers = asyncio.gather(body.perceive(), body.perceive())
    await asyncio.sleep(0)
    body.on_percept(_percept(3))
    await asyncio.sleep(0)
    body.on_percept(_percept(4))
    assert sorted(p.step for p in await callers) == [3, 4]


async def test_sync_body_says_ready_once_every_open_reader_is_done() -> None:
    sent: list[bytes] = []
    body = Body("a", sent.append, sync=True)
    first, second = body.reader(), body.reader()
    body.on_percept(_percept(4))
    assert (await first.next()).step == (await second.next()).step == 4
    first_waits = asyncio.ensure_future(first.next())
    await asyncio.sleep(0)
    assert sent == []  # the second reader is still busy with step 4
    second_waits = asyncio.ensure_future(second.next())
    await asyncio.sleep(0)
    assert [decode_command(p) for p in sent] == [Ready(4)]
    body.on_percept(_percept(6))
    assert (await first_waits).step == (await second_waits).step == 6
    idle = body.reader()  # opened, never read: it holds the world back
    first_waits = asyncio.ensure_future(first.next())
    second_waits = asyncio.ensure_future(second.next())
    await asyncio.sleep(0)
    assert [decode_command(p) for p in sent] == [Ready(4)]
    idle.close()  # until closed
    assert [decode_command(p) for p in sent] == [Ready(4), Ready(6)]
    idle.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        await idle.next()
    first_waits.cancel()  # a cancelled wait says nothing more, and keeps the cursor
    with pytest.raises(asyncio.CancelledError):
        await first_waits
    assert first.step == 6
    body.on_percept(_percept(8))
    assert (await second_waits).step == 8 and (await first.next()).step == 8
    first.close()  # a closed reader no longer counts: the second alone decides
    second_waits = asyncio.ensure_future(second.next())
    await asyncio.sleep(0)
    assert [decode_command(p) for p in sent] == [Ready(4), Ready(6), Ready(8)]
    second_waits.cancel()
    with pytest.raises(asyncio.CancelledError):
        await second_waits
