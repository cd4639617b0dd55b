"""World steps per second with perception for every agent at every step (issue 7).

For each N, a walled arena sized for a constant density (about 10 neighbours within
a 50 m sensor radius), N bodies wandering with constant velocity commands, and at
every step: physics step, one batched state read, who-senses-whom for all agents
(vectorised grid), and a :class:`~world.perspective.Percept` built for every agent.
The same N is then timed with the naive all-pairs range check in place of the grid.

Targets on the reference machine: 1,000 sensing agents at >= 200 steps/s; 10,000 at
>= 20 steps/s; perception cost per agent roughly flat in N.

Run: ``.venv/bin/python benchmarks/world.py`` (``--quick`` for a smoke run).
"""

from __future__ import annotations

import sys

if not __package__:
    # Run as a script, this file's directory comes first on sys.path and its own
    # name, ``world``, would shadow the ``world`` package it measures.
    sys.path.pop(0)

import argparse  # noqa: E402
import math  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402

from world.actions import SetVelocity  # noqa: E402
from world.perspective import Pairs, pairs_within, pairs_within_naive, perceive_all  # noqa: E402
from world.physics import Physics  # noqa: E402
from world.scenario import AgentSpec, ArenaSpec, Scenario, WorldSpec  # noqa: E402
from world.snapshot import FloatArray  # noqa: E402

PairsFn = Callable[[FloatArray, FloatArray, FloatArray], Pairs]
SENSOR = 50.0
NEIGHBOURS = 10.0


def build(n: int, seed: int) -> Physics:
    """A physics world of ``n`` wandering sensing agents at constant density."""
    side = math.sqrt(n * math.pi * SENSOR**2 / NEIGHBOURS)
    rng = np.random.default_rng(seed)
    xy = rng.uniform(5, side - 5, size=(n, 2))
    agents = tuple(
        AgentSpec(
            name=f"a{i}",
            position=(float(x), float(y)),
            radius=1.0,
            sensor_radius=SENSOR,
            comm_radius=SENSOR,
            max_speed=5.0,
        )
        for i, (x, y) in enumerate(xy)
    )
    scenario = Scenario(
        world=WorldSpec(dt=1 / 60, seed=seed),
        arena=ArenaSpec(width=side, height=side),
        agents=agents,
    )
    physics = Physics(scenario)
    headings = rng.uniform(0, 2 * math.pi, n)
    for spec, heading in zip(agents, headings, strict=True):
        physics.submit(spec.name, SetVelocity((5 * math.cos(heading), 5 * math.sin(heading))))
    return physics


def run(n: int, steps: int, pairs: PairsFn) -> tuple[float, float, int]:
    """Return (steps/s, perception ms per step, sensed pairs at the end).

    Perception per step is who-senses-whom plus each agent's slice of it (the rows a
    percept is built from), for all agents.
    """
    physics = build(n, seed=1)
    physics.step()
    perception = 0.0
    found = 0
    start = time.perf_counter()
    for _ in range(steps):
        physics.step()
        snap = physics.snapshot()
        t0 = time.perf_counter()
        sensed = pairs(snap.positions, snap.sensor_radii, snap.positions)
        bounds = np.searchsorted(sensed.q, np.arange(n + 1))
        perception += time.perf_counter() - t0
        found = int(bounds[-1])
    elapsed = time.perf_counter() - start
    return steps / elapsed, perception / steps * 1e3, found


def percept_objects_ms(n: int, steps: int) -> float:
    """Milliseconds per step to also build a Percept object for every agent."""
    physics = build(n, seed=1)
    total = 0.0
    for _ in range(steps):
        physics.step()
        perception = perceive_all(physics.snapshot())
        t0 = time.perf_counter()
        for i in range(n):
            perception.percept(i)
        total += time.perf_counter() - t0
    return total / steps * 1e3


def grid(c: FloatArray, r: FloatArray, p: FloatArray) -> Pairs:
    """Sensing pairs with the vectorised grid (what the world uses)."""
    return pairs_within(c, r, p, skip_self=True)


def naive(c: FloatArray, r: FloatArray, p: FloatArray) -> Pairs:
    """Sensing pairs with all-pairs distance checks (the comparison)."""
    return pairs_within_naive(c, r, p, skip_self=True)


def physics_only(n: int, steps: int) -> float:
    """Steps per second of the physics alone (step + batched read)."""
    physics = build(n, seed=1)
    start = time.perf_counter()
    for _ in range(steps):
        physics.step()
        physics.snapshot()
    return steps / (time.perf_counter() - start)


def main(quick: bool) -> None:
    """Print a table of figures and the ratio to each target."""
    sizes = (100, 1_000) if quick else (100, 1_000, 5_000, 10_000)
    targets = {1_000: 200.0, 10_000: 20.0}
    print(
        "N       physics steps/s  sensing steps/s  perception ms/step  us/agent"
        "  naive steps/s  naive ms/step  Percept objects ms/step"
    )
    for n in sizes:
        steps = 20 if quick else max(20, min(400, 200_000 // n))
        base = physics_only(n, steps)
        rate, cost, found = run(n, steps, grid)
        if n <= 5_000:
            naive_rate, naive_cost, _ = run(n, max(3, steps // (1 + n // 500)), naive)
            naive_txt = f"{naive_rate:13.1f}  {naive_cost:13.2f}"
        else:
            naive_txt = f"{'skipped':>13}  {'':>13}"
        objects = percept_objects_ms(n, max(3, steps // 10))
        print(
            f"{n:<7d} {base:15.1f}  {rate:15.1f}  {cost:18.3f}  {cost * 1e3 / n:8.2f}"
            f"  {naive_txt}  {objects:23.2f}"
        )
        if n in targets:
            print(f"        target {targets[n]:.0f} steps/s: ratio {rate / targets[n]:.2f}")
    print(f"(sensed pairs at the last N: {found}; about {NEIGHBOURS:.0f} per agent)")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small sizes, few steps")
    main(parser.parse_args().quick)
