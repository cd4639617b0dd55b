"""The perspective layer: what each agent senses and whom its radio reaches.

Everything here is a pure function of a :class:`~world.snapshot.Snapshot`: no space,
no clock, no I/O. This is the paper's ``AgentWorldPerspectiveLayer``: an agent's
:class:`Percept` holds its own pose and velocity and the agents and objects within
its sensor radius, and nothing else, and :class:`CommGraph` says which receivers a
sender's radio reaches.

Who-senses-whom is computed for all agents at once with a vectorised uniform grid
(cells as wide as the largest radius, so every neighbour lies in the 3×3 block of
cells around the query), which is close to linear in N. :func:`pairs_within_naive`
is the all-pairs reference used by tests and the benchmark.

Distances are centre to centre and a radius is inclusive: a point exactly at
distance r is in range. Coordinates are world units of ordinary magnitude (differences
far above 1e-150 or zero, |x| far below 1e150, so squared distances neither
underflow nor overflow), as every scenario has.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from world.snapshot import FloatArray, Snapshot

__all__ = [
    "CommGraph",
    "IntArray",
    "Pairs",
    "Percept",
    "Perception",
    "SeenAgent",
    "SeenObject",
    "comm_graph",
    "decode_percept",
    "encode_percept",
    "in_comm_range",
    "pairs_within",
    "pairs_within_naive",
    "perceive_all",
]

IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True, slots=True, eq=False)
class Pairs:
    """Directed pairs: query ``q[k]`` reaches point ``p[k]``; ``q`` is ascending."""

    q: IntArray
    p: IntArray

    def as_set(self) -> set[tuple[int, int]]:
        """Return the pairs as a set of tuples (for tests and comparisons)."""
        return set(zip(self.q.tolist(), self.p.tolist(), strict=True))


def pairs_within(
    centres: FloatArray, radii: FloatArray, points: FloatArray, *, skip_self: bool
) -> Pairs:
    """Find every (i, j) with ``|points[j] - centres[i]| <= radii[i]``, vectorised.

    Points are bucketed into square cells as wide as the largest radius, numbered
    column-major, so the 3×3 block around a query is three runs of consecutive cells
    (one per column) and therefore three slices of the cell-sorted points. No Python
    loop runs per agent.

    Args:
        centres: (M, 2) query centres.
        radii: (M,) query radii (>= 0).
        points: (P, 2) points to find.
        skip_self: Leave out (i, i) pairs (when centres and points are the same set).

    Returns:
        The pairs grouped by ascending query index; within a query, points come in
        a fixed (cell, index) order, so the result is deterministic.
    """
    empty = Pairs(np.empty(0, np.int64), np.empty(0, np.int64))
    if len(centres) == 0 or len(points) == 0:
        return empty
    reach = 2  # cells per radius: a query scans (2·reach + 1)² cells of side r/reach
    # Any cell at least r_max / reach is correct. Pad it for rounding (a distance
    # that rounds down to r must not straddle one cell too many), give zero radii
    # a positive cell, and cap the number of cells so tiny radii stay cheap.
    # The last two floors keep cell indices far from int64 limits and subnormals.
    extent = float(max(np.abs(centres).max(), np.abs(points).max()))
    span = float(max(np.ptp(centres, axis=0).max(), np.ptp(points, axis=0).max()))
    padded = float(radii.max()) * (1 + 1e-9) + 8 * np.finfo(np.float64).eps * extent
    cell = max(padded / reach, span / (2 * np.sqrt(len(points)) + 16), extent * 1e-12, 1e-290)
    qcell = np.floor(centres / cell).astype(np.int64)
    pcell = np.floor(points / cell).astype(np.int64)
    low = np.minimum(qcell.min(axis=0), pcell.min(axis=0)) - reach
    high = np.maximum(qcell.max(axis=0), pcell.max(axis=0)) + reach
    rows = int(high[1] - low[1] + 1)
    cells = int(high[0] - low[0] + 1) * rows
    pkey = (pcell[:, 0] - low[0]) * rows + (pcell[:, 1] - low[1])
    order = np.argsort(pkey, kind="stable")
    # first[k] = position in ``order`` of the first point in a cell >= k.
    first = np.zeros(cells + 1, np.int64)
    np.cumsum(np.bincount(pkey, minlength=cells), out=first[1:])
    qkey = (qcell[:, 0] - low[0]) * rows + (qcell[:, 1] - low[1])
    columns = qkey[:, None] + rows * np.arange(-reach, reach + 1, dtype=np.int64)[None, :]
    starts = first[columns - reach]
    counts = first[columns + reach + 1] - starts
    flat_counts = counts.reshape(-1)
    total = int(flat_counts.sum())
    if total == 0:
        return empty
    run_start = np.repeat(starts.reshape(-1) - (np.cumsum(flat_counts) - flat_counts), flat_counts)
    p = order[run_start + np.arange(total)]
    q = np.repeat(np.arange(len(centres), dtype=np.int64), counts.sum(axis=1))
    dx = points[:, 0][p] - centres[:, 0][q]
    dy = points[:, 1][p] - centres[:, 1][q]
    keep = dx * dx + dy * dy <= radii[q] ** 2
    if skip_self:
        keep &= q != p
    return Pairs(q[keep], p[keep])


def pairs_within_naive(
    centres: FloatArray, radii: FloatArray, points: FloatArray, *, skip_self: bool
) -> Pairs:
    """The all-pairs reference for :func:`pairs_within`: O(M·P) distance checks.

    Works in row blocks so memory stays bounded; the same pair set, sorted by (q, p).
    """
    found_q: list[IntArray] = []
    found_p: list[IntArray] = []
    block = 512
    for start in range(0, len(centres), block):
        chunk = centres[start : start + block]
        delta = points[None, :, :] - chunk[:, None, :]
        inside = np.einsum("ijk,ijk->ij", delta, delta) <= radii[start : start + block, None] ** 2
        if skip_self:
            rows = np.arange(len(chunk))
            cols = rows + start
            valid = cols < len(points)
            inside[rows[valid], cols[valid]] = False
        q, p = np.nonzero(inside)
        found_q.append(q.astype(np.int64) + start)
        found_p.append(p.astype(np.int64))
    if not found_q:
        return Pairs(np.empty(0, np.int64), np.empty(0, np.int64))
    return Pairs(np.concatenate(found_q), np.concatenate(found_p))


@dataclass(frozen=True, slots=True)
class SeenAgent:
    """Another agent as a sensor reports it."""

    name: str
    position: tuple[float, float]
    velocity: tuple[float, float]


@dataclass(frozen=True, slots=True)
class SeenObject:
    """An object as a sensor reports it."""

    name: str
    kind: str
    position: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Percept:
    """Everything one agent learns from its sensors at one step.

    Attributes:
        agent: Whose percept this is.
        step: The world step it was taken at.
        time: Simulated seconds at that step.
        position: The agent's own centre.
        velocity: The agent's own velocity.
        angle: The agent's own heading in radians.
        agents: Other agents within the sensor radius, by name.
        objects: Objects within the sensor radius, by name.
        events: Things that happened to this agent since its last percept (action
            results, sensor contacts), oldest first, as short strings such as
            ``"sensor_begin destination"`` or ``"act pick_up victim1 ok"``.
        final: The world's last percept: the run ended at this step and no
            percept follows (every agent gets one, whatever its sensor period).
    """

    agent: str
    step: int
    time: float
    position: tuple[float, float]
    velocity: tuple[float, float]
    angle: float
    agents: tuple[SeenAgent, ...] = ()
    objects: tuple[SeenObject, ...] = ()
    events: tuple[str, ...] = ()
    final: bool = False


@dataclass(frozen=True, slots=True, eq=False)
class Perception:
    """Who senses whom at one step, for all agents; builds percepts on demand."""

    snapshot: Snapshot
    agent_pairs: Pairs
    object_pairs: Pairs

    def sensed_agents(self, i: int) -> IntArray:
        """Rows of the agents that agent row ``i`` senses, ascending."""
        return _slice(self.agent_pairs, i)

    def sensed_objects(self, i: int) -> IntArray:
        """Rows of the objects that agent row ``i`` senses, ascending."""
        return _slice(self.object_pairs, i)

    def percept(self, i: int, events: tuple[str, ...] = (), *, final: bool = False) -> Percept:
        """Build the percept of agent row ``i`` (with ``events`` attached)."""
        snap = self.snapshot
        pos = snap.positions
        vel = snap.velocities
        agents = tuple(
            SeenAgent(
                snap.agents[j],
                (float(pos[j, 0]), float(pos[j, 1])),
                (float(vel[j, 0]), float(vel[j, 1])),
            )
            for j in self.sensed_agents(i).tolist()
        )
        opos = snap.object_positions
        objects = tuple(
            SeenObject(
                snap.objects[j], snap.object_kinds[j], (float(opos[j, 0]), float(opos[j, 1]))
            )
            for j in self.sensed_objects(i).tolist()
        )
        return Percept(
            agent=snap.agents[i],
            step=snap.step,
            time=snap.time,
            position=(float(pos[i, 0]), float(pos[i, 1])),
            velocity=(float(vel[i, 0]), float(vel[i, 1])),
            angle=float(snap.angles[i]),
            agents=agents,
            objects=objects,
            events=events,
            final=final,
        )


def perceive_all(snapshot: Snapshot) -> Perception:
    """Compute who senses which agents and objects, for every agent at once."""
    return Perception(
        snapshot,
        pairs_within(snapshot.positions, snapshot.sensor_radii, snapshot.positions, skip_self=True),
        pairs_within(
            snapshot.positions, snapshot.sensor_radii, snapshot.object_positions, skip_self=False
        ),
    )


@dataclass(frozen=True, slots=True, eq=False)
class CommGraph:
    """Directed radio reachability at one step: sender row → receiver rows."""

    agents: tuple[str, ...]
    pairs: Pairs

    def reaches(self, sender: str, receiver: str) -> bool:
        """True when ``receiver`` is within ``sender``'s comm radius."""
        i, j = self.agents.index(sender), self.agents.index(receiver)
        return bool(np.isin(j, _slice(self.pairs, i)))

    def neighbours(self, sender: str) -> tuple[str, ...]:
        """Names of the agents ``sender``'s radio reaches, in row order."""
        return tuple(self.agents[j] for j in _slice(self.pairs, self.agents.index(sender)).tolist())


def comm_graph(snapshot: Snapshot) -> CommGraph:
    """Compute radio reachability for all agents at once."""
    return CommGraph(
        snapshot.agents,
        pairs_within(snapshot.positions, snapshot.comm_radii, snapshot.positions, skip_self=True),
    )


def in_comm_range(snapshot: Snapshot, sender: str, receiver: str) -> bool:
    """True when ``receiver`` is within ``sender``'s comm radius (one distance check).

    Raises:
        KeyError: either name is not an agent of the snapshot.
    """
    i, j = snapshot.index(sender), snapshot.index(receiver)
    if i == j:
        return True
    dx, dy = snapshot.positions[j] - snapshot.positions[i]
    return bool(dx * dx + dy * dy <= snapshot.comm_radii[i] ** 2)


def encode_percept(percept: Percept) -> bytes:
    """Encode a percept for the wire (the content of the world's percept message)."""
    return json.dumps(
        {
            "agent": percept.agent,
            "step": percept.step,
            "time": percept.time,
            "position": percept.position,
            "velocity": percept.velocity,
            "angle": percept.angle,
            "agents": [[a.name, a.position, a.velocity] for a in percept.agents],
            "objects": [[o.name, o.kind, o.position] for o in percept.objects],
            "events": percept.events,
            "final": percept.final,
        }
    ).encode()


def decode_percept(payload: bytes) -> Percept:
    """Decode a percept produced by :func:`encode_percept`.

    Raises:
        ValueError: the payload is not a percept (names the missing field).
    """
    data = json.loads(payload)
    try:
        final = data["final"]
        if not isinstance(final, bool):
            raise ValueError(f"'final' must be true or false, not {final!r}")
        return Percept(
            agent=str(data["agent"]),
            step=int(data["step"]),
            time=float(data["time"]),
            position=_pair(data["position"]),
            velocity=_pair(data["velocity"]),
            angle=float(data["angle"]),
            agents=tuple(SeenAgent(str(n), _pair(p), _pair(v)) for n, p, v in data["agents"]),
            objects=tuple(SeenObject(str(n), str(k), _pair(p)) for n, k, p in data["objects"]),
            events=tuple(str(e) for e in data["events"]),
            final=final,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"percept: missing or malformed field ({exc})") from exc


def _pair(value: list[float]) -> tuple[float, float]:
    x, y = value
    return (float(x), float(y))


def _slice(pairs: Pairs, i: int) -> IntArray:
    lo = int(np.searchsorted(pairs.q, i, side="left"))
    hi = int(np.searchsorted(pairs.q, i, side="right"))
    return pairs.p[lo:hi]
