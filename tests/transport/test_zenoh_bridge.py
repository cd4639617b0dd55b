"""The bridge hands items from foreign threads to the loop, bounded and in order."""

from __future__ import annotations

import asyncio
import queue
import threading

import pytest
import zenoh

from agentrt.transport.zenoh_bridge import FEED_BATCH, BridgeClosedError, LoopBridge
from agentrt.transport.zenoh_config import ZenohSettings, open_session


def push_all(bridge: LoopBridge[int], count: int) -> None:
    for i in range(count):
        bridge.push(i)


async def test_items_from_a_thread_arrive_in_order() -> None:
    bridge: LoopBridge[int] = LoopBridge(asyncio.get_running_loop(), 8)
    thread = threading.Thread(target=push_all, args=(bridge, 1000))
    thread.start()
    received = [await bridge.get() for _ in range(1000)]
    await asyncio.to_thread(thread.join)
    assert received == list(range(1000))
    stats = bridge.statistics()
    assert stats.pushed == stats.delivered == 1000


async def test_a_full_bridge_blocks_the_pusher_until_the_loop_consumes() -> None:
    bridge: LoopBridge[int] = LoopBridge(asyncio.get_running_loop(), 2)
    bridge.push(1)
    bridge.push(2)
    third_pushed = threading.Event()

    def pusher() -> None:
        bridge.push(3)  # no slot is free until the loop consumes
        third_pushed.set()

    thread = threading.Thread(target=pusher)
    thread.start()
    # The loop has not consumed anything, so the third item cannot be in yet,
    # however far the pusher thread has got.
    assert bridge.statistics().pushed == 2
    assert not third_pushed.is_set()
    assert await bridge.get() == 1  # frees one slot, so the third push can finish
    await asyncio.to_thread(third_pushed.wait)
    assert [await bridge.get(), await bridge.get()] == [2, 3]
    await asyncio.to_thread(thread.join)


async def test_close_releases_a_blocked_pusher_and_drops_its_item() -> None:
    bridge: LoopBridge[int] = LoopBridge(asyncio.get_running_loop(), 1)
    bridge.push(1)
    thread = threading.Thread(target=bridge.push, args=(2,))
    thread.start()
    # Whether the pusher is already blocked or not yet started, close() must end it.
    bridge.close()
    await asyncio.to_thread(thread.join)
    assert await bridge.get() == 1
    with pytest.raises(BridgeClosedError):
        await bridge.get()
    assert bridge.statistics().dropped_closed == 1


async def test_close_wakes_a_waiting_getter() -> None:
    bridge: LoopBridge[int] = LoopBridge(asyncio.get_running_loop(), 1)
    getter = asyncio.ensure_future(bridge.get())
    await asyncio.sleep(0)
    bridge.close()
    with pytest.raises(BridgeClosedError):
        await getter


async def test_a_handler_consumes_on_the_loop_and_survives_its_own_errors() -> None:
    loop = asyncio.get_running_loop()
    seen: list[int] = []
    done = loop.create_future()

    def handler(item: int) -> None:
        assert threading.current_thread() is threading.main_thread()
        if item == 1:
            raise RuntimeError("bad item")
        seen.append(item)
        if item == 3:
            done.set_result(None)

    bridge: LoopBridge[int] = LoopBridge(loop, 1, handler)
    thread = threading.Thread(target=push_all, args=(bridge, 4))
    thread.start()
    await done
    await asyncio.to_thread(thread.join)
    assert seen == [0, 2, 3]


async def test_capacity_must_be_positive() -> None:
    with pytest.raises(ValueError, match="at least 1"):
        LoopBridge(asyncio.get_running_loop(), 0)


class WakeUps:
    """Counts the loop's wake-ups from other threads (``call_soon_threadsafe``)."""

    def __init__(self, loop: asyncio.AbstractEventLoop, monkeypatch: pytest.MonkeyPatch) -> None:
        self.count = 0
        schedule = loop.call_soon_threadsafe

        def counting(callback: object, *args: object) -> asyncio.Handle:
            self.count += 1
            return schedule(callback, *args)  # type: ignore[arg-type]

        monkeypatch.setattr(loop, "call_soon_threadsafe", counting)


async def test_a_burst_from_a_thread_costs_one_loop_wake_up(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    loop = asyncio.get_running_loop()
    wake_ups = WakeUps(loop, monkeypatch)
    bridge: LoopBridge[int] = LoopBridge(loop, 1000)
    # The loop does not run while the thread pushes, so the burst is one hand-over.
    thread = threading.Thread(target=push_all, args=(bridge, 500))
    thread.start()
    thread.join()
    assert wake_ups.count == 1
    assert [await bridge.get() for _ in range(500)] == list(range(500))
    await asyncio.sleep(0)  # one loop pass: the scheduled hand-over runs (finding nothing)
    bridge.push(500)  # after the hand-over, the next item wakes the loop again
    assert wake_ups.count == 2
    assert await bridge.get() == 500


class FakeChannel:
    """A zenoh FIFO channel's two calls over a thread-safe queue; ``close`` ends it."""

    _END = object()

    def __init__(self, items: range | list[int] = ()) -> None:  # type: ignore[assignment]
        self._queue: queue.SimpleQueue[object] = queue.SimpleQueue()
        for item in items:
            self._queue.put(item)

    def put(self, item: int) -> None:
        self._queue.put(item)

    def close(self) -> None:
        self._queue.put(self._END)

    def _take(self, item: object) -> int:
        if item is self._END:
            self._queue.put(self._END)
            raise RuntimeError("channel is empty and closed")
        assert isinstance(item, int)
        return item

    def recv(self) -> int:
        return self._take(self._queue.get())

    def try_recv(self) -> int | None:
        try:
            return self._take(self._queue.get_nowait())
        except queue.Empty:
            return None


def feeding_threads(name: str) -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == f"agentrt-feed {name}"]


def join_feeding_threads(name: str) -> None:
    for thread in feeding_threads(name):
        thread.join(5)


async def test_a_fed_channel_arrives_converted_in_order_one_wake_up_per_batch(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    loop = asyncio.get_running_loop()
    wake_ups = WakeUps(loop, monkeypatch)
    count = 2 * FEED_BATCH + 10
    channel = FakeChannel(range(count))  # all queued before the thread starts
    bridge: LoopBridge[int] = LoopBridge(loop, 10 * FEED_BATCH)
    bridge.feed(channel, lambda x: -x, "ordered")
    received = [await bridge.get() for _ in range(count)]
    assert received == [-i for i in range(count)]
    assert wake_ups.count <= 3  # batches of FEED_BATCH, not one wake-up per item
    channel.close()
    await asyncio.to_thread(join_feeding_threads, "ordered")
    assert feeding_threads("ordered") == []


async def test_a_full_bridge_blocks_its_feeding_thread_and_loses_nothing() -> None:
    loop = asyncio.get_running_loop()
    channel = FakeChannel()
    bridge: LoopBridge[int] = LoopBridge(loop, 4)
    bridge.feed(channel, int, "full")
    for i in range(4):
        channel.put(i)
    assert [await bridge.get() for _ in range(4)] == [0, 1, 2, 3]
    for i in range(4, 4 + 3 * FEED_BATCH):
        channel.put(i)  # far more than the bridge holds: the thread waits for room
    received = [await bridge.get() for _ in range(3 * FEED_BATCH)]
    assert received == list(range(4, 4 + 3 * FEED_BATCH))
    assert bridge.statistics().blocked >= 1
    bridge.close()
    channel.close()
    await asyncio.to_thread(join_feeding_threads, "full")
    assert feeding_threads("full") == []


# zenoh-python 1.10's stubs leave undeclare() and close() unannotated (type: ignore below).
async def test_a_fed_bridge_gets_samples_from_a_real_zenoh_channel(endpoint: str) -> None:
    session = open_session(ZenohSettings(listen=(endpoint,)))
    try:
        subscriber = session.declare_subscriber("bridge/t", zenoh.handlers.FifoChannel(64))
        bridge: LoopBridge[bytes] = LoopBridge(asyncio.get_running_loop(), 16)
        bridge.feed(subscriber.handler, lambda s: s.payload.to_bytes(), "bridge/t")
        publisher = session.declare_publisher(
            "bridge/t", congestion_control=zenoh.CongestionControl.BLOCK
        )

        def put_all() -> None:  # off the loop: the channel and the bridge hold fewer than 200
            for i in range(200):
                publisher.put(str(i).encode())

        putting = asyncio.create_task(asyncio.to_thread(put_all))
        assert [await bridge.get() for _ in range(200)] == [str(i).encode() for i in range(200)]
        await putting
        bridge.close()
        subscriber.undeclare()  # type: ignore[no-untyped-call]  # closes the channel
        await asyncio.to_thread(join_feeding_threads, "bridge/t")
        assert feeding_threads("bridge/t") == []
    finally:
        session.close()  # type: ignore[no-untyped-call]


async def test_a_sample_that_cannot_be_converted_is_dropped_alone() -> None:
    def convert(item: int) -> int:
        if item == 2:
            raise ValueError("bad sample")
        return item

    channel = FakeChannel(range(5))
    bridge: LoopBridge[int] = LoopBridge(asyncio.get_running_loop(), 16)
    bridge.feed(channel, convert, "convert")
    assert [await bridge.get() for _ in range(4)] == [0, 1, 3, 4]
    channel.close()
    await asyncio.to_thread(join_feeding_threads, "convert")
    assert feeding_threads("convert") == []
