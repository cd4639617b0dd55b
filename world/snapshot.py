"""An immutable picture of the world at one step, read in one batch from pymunk.

The snapshot is the only thing the perspective layer, the recorder and the renderer
see: none of them touches the ``pymunk.Space``. Arrays are read-only; row ``i`` of
every agent array belongs to ``agents[i]`` and row ``j`` of every object array to
``objects[j]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

__all__ = ["FloatArray", "Snapshot"]

FloatArray = npt.NDArray[np.float64]
"""A float64 numpy array; shapes are given where used."""


@dataclass(frozen=True, slots=True, eq=False)
class Snapshot:
    """The world at ``step`` (simulated ``time`` = step × dt).

    Attributes:
        agents: Agent names, in scenario order.
        positions: (N, 2) body centres.
        velocities: (N, 2) body velocities.
        angles: (N,) body angles in radians.
        radii: (N,) body radii.
        sensor_radii: (N,) sensing ranges, centre to centre.
        comm_radii: (N,) radio ranges, centre to centre.
        objects: Names of the objects still in the world.
        object_kinds: Their kinds, aligned with ``objects``.
        object_positions: (M, 2) their positions.
        object_radii: (M,) their radii.
        carried: Names of the objects an agent is carrying (their positions are
            their carriers').
    """

    step: int
    time: float
    agents: tuple[str, ...]
    positions: FloatArray
    velocities: FloatArray
    angles: FloatArray
    radii: FloatArray
    sensor_radii: FloatArray
    comm_radii: FloatArray
    objects: tuple[str, ...]
    object_kinds: tuple[str, ...]
    object_positions: FloatArray
    object_radii: FloatArray
    carried: frozenset[str] = frozenset()

    def __post_init__(self) -> None:
        for name in (
            "positions",
            "velocities",
            "angles",
            "radii",
            "sensor_radii",
            "comm_radii",
            "object_positions",
            "object_radii",
        ):
            array: FloatArray = getattr(self, name)
            array.flags.writeable = False

    def index(self, agent: str) -> int:
        """Return the row of ``agent``; raises KeyError for an unknown agent."""
        try:
            return self.agents.index(agent)
        except ValueError:
            raise KeyError(agent) from None
