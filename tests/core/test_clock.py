"""Clocks: the virtual clock moves by advance() or by autojump, never by sleeping."""

from __future__ import annotations

import asyncio

import pytest

from agentrt.clock import Clock, RealClock, VirtualClock


def test_both_clocks_satisfy_the_protocol() -> None:
    assert isinstance(RealClock(), Clock)
    assert isinstance(VirtualClock(), Clock)


async def test_advance_fires_timers_in_deadline_order_and_lands_exactly() -> None:
    clock = VirtualClock(start=10.0)
    woke: list[tuple[str, float]] = []

    async def sleeper(name: str, delay: float) -> None:
        await clock.sleep(delay)
        woke.append((name, clock.now()))

    async with asyncio.TaskGroup() as tg:
        for name, delay in [("late", 3.0), ("early", 1.0), ("mid", 2.0), ("never", 9.0)]:
            tg.create_task(sleeper(name, delay))
        await clock.wait_all_tasks_blocked()
        assert clock.pending_timers == 4
        await clock.advance(2.5)
        assert woke == [("early", 11.0), ("mid", 12.0)]
        assert clock.now() == 12.5
        await clock.advance(7.0)
    assert woke[2:] == [("late", 13.0), ("never", 19.0)]


async def test_autojump_runs_a_long_timeline_without_waiting() -> None:
    clock = VirtualClock(autojump=True)
    stamps: list[float] = []
    for _ in range(5):
        await clock.sleep(3600.0)
        stamps.append(clock.now())
    assert stamps == [3600.0, 7200.0, 10800.0, 14400.0, 18000.0]


async def test_autojump_waits_until_every_task_is_blocked() -> None:
    clock = VirtualClock(autojump=True)
    event = asyncio.Event()
    order: list[str] = []

    async def busy() -> None:
        for _ in range(50):
            await asyncio.sleep(0)
        order.append("busy done")
        event.set()

    async def timer() -> None:
        await clock.sleep(1.0)
        order.append(f"timer at {clock.now()}")

    async with asyncio.TaskGroup() as tg:
        tg.create_task(timer())
        tg.create_task(busy())
    assert order == ["busy done", "timer at 1.0"]


async def test_cancelled_sleep_leaves_no_timer() -> None:
    clock = VirtualClock()
    task = asyncio.create_task(clock.sleep(5.0))
    await clock.wait_all_tasks_blocked()
    task.cancel()
    with pytest.raises(asyncio.CancelledError):
        await task
    assert clock.pending_timers == 0
    await clock.advance(10.0)
    assert clock.now() == 10.0


async def test_past_deadline_returns_after_one_checkpoint() -> None:
    clock = VirtualClock(start=5.0)
    await clock.sleep_until(1.0)
    assert clock.now() == 5.0


async def test_negative_advance_is_refused() -> None:
    with pytest.raises(ValueError, match="delta"):
        await VirtualClock().advance(-1.0)


async def test_real_clock_is_monotonic_and_sleeps() -> None:
    clock = RealClock()
    before = clock.now()
    await clock.sleep(0.0)
    await clock.sleep_until(before)
    assert clock.now() >= before
