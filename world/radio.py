"""The radio model: which messages between embodied agents arrive, and when.

A message from one embodied agent to another is delivered only if the receiver is
within the sender's comm radius at send time; an in-range message is then lost with
the scenario's loss probability, and otherwise arrives ``latency`` simulated seconds
later (rounded up to whole steps). Every decision is a :class:`MessageRecord`, which
the world records; the sender is told nothing, as with a real radio.

Receivers that have no body in the world (platform services such as the AMS or DF)
are wired, not radio: their messages are relayed at once and recorded as
:attr:`Outcome.WIRED`.

The loss draw uses the one RNG the radio is given, in the order messages are sent,
so a seed and an input log reproduce the same losses.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from enum import StrEnum
from typing import final

import numpy as np

from world.perspective import in_comm_range
from world.scenario import CommsSpec
from world.snapshot import Snapshot

__all__ = ["MessageRecord", "Outcome", "Radio"]


class Outcome(StrEnum):
    """What happened to one message to one receiver."""

    DELIVERED = "delivered"
    OUT_OF_RANGE = "out_of_range"
    LOST = "lost"
    WIRED = "wired"

    @property
    def arrives(self) -> bool:
        """True for outcomes that put the message in the receiver's inbox."""
        return self in (Outcome.DELIVERED, Outcome.WIRED)


@dataclass(frozen=True, slots=True)
class MessageRecord:
    """One routing decision.

    Attributes:
        step: World step at which the message was sent.
        sender: Sending agent.
        receiver: Addressed agent.
        performative: The ACL performative, for logs and the renderer.
        outcome: What happened.
        deliver_step: Step at which it reaches the inbox (None when it never does).
    """

    step: int
    sender: str
    receiver: str
    performative: str
    outcome: Outcome
    deliver_step: int | None


@final
class Radio:
    """Decides and schedules deliveries; owns the queue of messages in flight."""

    def __init__(self, comms: CommsSpec, dt: float, rng: np.random.Generator) -> None:
        self._loss = comms.loss
        self._delay = math.ceil(comms.latency / dt - 1e-9) if comms.latency > 0 else 0
        self._rng = rng
        self._in_flight: list[tuple[int, int, str, bytes]] = []
        self._counter = 0

    def send(
        self,
        snapshot: Snapshot,
        sender: str,
        receivers: tuple[str, ...],
        performative: str,
        payload: bytes,
    ) -> list[MessageRecord]:
        """Route one message sent at ``snapshot.step``; return one record per receiver.

        ``payload`` is what each receiver gets, untouched.
        """
        records = []
        embodied = set(snapshot.agents)
        for receiver in receivers:
            deliver: int | None = None
            if receiver not in embodied or sender not in embodied:
                outcome = Outcome.WIRED
                deliver = snapshot.step
            elif not in_comm_range(snapshot, sender, receiver):
                outcome = Outcome.OUT_OF_RANGE
            elif self._loss > 0 and self._rng.random() < self._loss:
                outcome = Outcome.LOST
            else:
                outcome = Outcome.DELIVERED
                deliver = snapshot.step + self._delay
            if deliver is not None:
                heapq.heappush(self._in_flight, (deliver, self._counter, receiver, payload))
                self._counter += 1
            records.append(
                MessageRecord(snapshot.step, sender, receiver, performative, outcome, deliver)
            )
        return records

    def due(self, step: int) -> list[tuple[str, bytes]]:
        """Pop the (receiver, payload) pairs due by ``step``, in send order."""
        out = []
        while self._in_flight and self._in_flight[0][0] <= step:
            _, _, receiver, payload = heapq.heappop(self._in_flight)
            out.append((receiver, payload))
        return out

    @property
    def in_flight(self) -> int:
        """Messages scheduled but not yet due."""
        return len(self._in_flight)
