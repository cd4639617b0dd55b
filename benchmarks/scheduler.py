"""Benchmark the Design-to-Criteria scheduler on seeded random structures.

Prints, per size from 5 to 1,000 methods, the time per schedule, and on structures
small enough for the exhaustive scheduler the ratio of the heuristic's best rating
to the optimum (issue 6 targets: at least 0.98 on average and never below 0.9 up
to 10 methods; 1,000 methods in under 2 s).

The ratio is measured on one scale: the heuristic's best is rated together with
every schedule the exhaustive search built, and its rating is divided by the best
rating of that set (1.0 when every candidate ties).

Run: ``.venv/bin/python benchmarks/scheduler.py [--seeds N] [--sizes 5,10,100,1000]``
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from dataclasses import dataclass
from pathlib import Path

# Run as a script, this file's directory comes first on sys.path and this module
# would shadow the ``scheduler`` package: put the repository root there instead.
if __package__ in (None, ""):
    sys.path[0] = str(Path(__file__).resolve().parents[1])

import taems  # noqa: E402
from scheduler import Criteria, TooLargeError, exhaustive_schedule, rate, schedule  # noqa: E402

QAFS = ("q_max", "q_sum", "q_min", "q_seq_sum", "q_exactly_one", "q_sum_all", "q_seq_min")
EXHAUSTIVE_LIMIT = 40_000  # orders per exhaustive run; larger structures are skipped (counted)
CRITERIA = (
    Criteria(quality=0.5, duration=0.4, cost=0.1),
    Criteria(quality=1.0),
    Criteria(quality=0.3, duration=0.2, cost=0.5),
)


@dataclass(frozen=True)
class Config:
    """What to run."""

    sizes: tuple[int, ...]
    seeds: int
    exhaustive_up_to: int


def random_structure(methods: int, seed: int) -> taems.Structure:
    """A seeded random one-agent structure with ``methods`` methods.

    A tree of tasks with random QAFs (branching 2 to 4), methods with one or two
    outcomes, some deadlines and earliest start times, and random enables,
    facilitates and hinders between methods (about one NLE per four methods).
    """
    rng = random.Random(seed)
    lines: list[str] = []
    labels = [f"M{i}" for i in range(methods)]
    counter = 0

    def build(items: list[str], root: bool) -> str:
        nonlocal counter
        counter += 1
        label = "Root" if root else f"T{counter}"
        if len(items) <= 4 and (root is False or len(items) <= 2):
            children = items
        else:
            parts = rng.randint(2, min(4, len(items)))
            cuts = sorted(rng.sample(range(1, len(items)), parts - 1))
            groups = [items[a:b] for a, b in zip([0, *cuts], [*cuts, len(items)], strict=True)]
            children = [g[0] if len(g) == 1 else build(g, False) for g in groups]
        qaf = "q_sum" if root else rng.choice(QAFS)
        spec = "spec_task_group" if root else "spec_task"
        extra = ""
        if not root and rng.random() < 0.15:
            extra = f" (deadline {rng.randint(len(items) * 2, len(items) * 6)})"
        lines.append(
            f"({spec} (label {label}) (agent A) (subtasks {' '.join(children)}) (qaf {qaf}){extra})"
        )
        return label

    build(labels, True)
    for label in labels:
        outcomes = []
        if rng.random() < 0.3:
            p = rng.choice((0.2, 0.5, 0.8))
            dists = [(p, "good"), (round(1 - p, 2), "poor")]
        else:
            dists = [(1.0, "default")]
        for density, name in dists:
            q = rng.randint(1, 10) if name != "poor" else rng.randint(0, 3)
            d = rng.randint(1, 6)
            c = rng.randint(1, 8)
            outcomes.append(
                f"({name} (density {density}) (quality_distribution {q} 1)"
                f" (duration_distribution {d} 1) (cost_distribution {c} 1))"
            )
        extra = f" (earliest_start_time {rng.randint(0, 5)})" if rng.random() < 0.1 else ""
        body = " ".join(outcomes)
        lines.append(f"(spec_method (label {label}) (agent A){extra} (outcomes {body}))")
    for n in range(max(1, methods // 4)):
        a, b = rng.sample(range(methods), 2) if methods > 1 else (0, 0)
        if a == b:
            continue
        a, b = min(a, b), max(a, b)  # forward only: no cycles of enables
        kind = rng.choice(("enables", "facilitates", "hinders"))
        powers = ""
        if kind != "enables":
            powers = f" (quality_power {rng.choice((0.2, 0.5))} 1) (duration_power 0.5 1)"
        lines.append(f"(spec_{kind} (label N{n}) (from M{a}) (to M{b}){powers})")
    return taems.loads("\n".join(lines), file=f"<random {methods} seed {seed}>")


def dense_structure(methods: int) -> taems.Structure:
    """A structure whose best schedule runs every method: ``q_sum_all`` tasks of four.

    Every method has two-point quality and duration distributions, and a chain of
    facilitates links neighbouring tasks, so the evaluation does real work.
    """
    lines: list[str] = []
    tasks = [f"T{t}" for t in range(max(1, methods // 4))]
    roots = " ".join(tasks)
    lines.append(f"(spec_task_group (label Root) (agent A) (subtasks {roots}) (qaf q_sum))")
    for t, task in enumerate(tasks):
        kids = [f"M{t}_{i}" for i in range(4)]
        children = " ".join(kids)
        lines.append(f"(spec_task (label {task}) (agent A) (subtasks {children}) (qaf q_sum_all))")
        for kid in kids:
            lines.append(
                f"(spec_method (label {kid}) (agent A) (outcomes (default (density 1)"
                " (quality_distribution 2 0.5 4 0.5) (duration_distribution 1 0.5 3 0.5)"
                " (cost_distribution 1 1))))"
            )
        if t + 1 < len(tasks):
            lines.append(
                f"(spec_facilitates (label F{t}) (from M{t}_0) (to M{t + 1}_1)"
                " (quality_power 0.5 1) (duration_power 0.5 1))"
            )
    return taems.loads("\n".join(lines), file=f"<dense {methods}>")


def ratio_to_optimum(structure: taems.Structure, criteria: Criteria) -> float | None:
    """The heuristic's best rating over the optimum's, or ``None`` if too large."""
    try:
        exact = exhaustive_schedule(structure, criteria, limit=EXHAUSTIVE_LIMIT)
    except TooLargeError:
        return None
    heuristic = schedule(structure, criteria).best
    assert heuristic is not None
    ratings = rate([heuristic, *exact.ranked], criteria)
    top = max(ratings)
    if top <= 0:
        return 1.0 if ratings[0] == top else 0.0
    return max(0.0, ratings[0]) / top


def main(config: Config) -> None:
    """Run the benchmark and print its figures."""
    print(
        f"{'methods':>8} {'runs':>5} {'ms/schedule':>12} {'max ms':>8}"
        f" {'ratio avg':>10} {'ratio min':>10} {'exact runs':>10}"
    )
    worst_small: list[float] = []
    for size in config.sizes:
        times: list[float] = []
        ratios: list[float] = []
        runs = config.seeds if size <= 100 else max(1, config.seeds // 5)
        for seed in range(runs):
            structure = random_structure(size, seed)
            for criteria in CRITERIA:
                start = time.perf_counter()
                schedule(structure, criteria)
                times.append(time.perf_counter() - start)
                if size <= config.exhaustive_up_to:
                    ratio = ratio_to_optimum(structure, criteria)
                    if ratio is not None:
                        ratios.append(ratio)
        avg = f"{statistics.fmean(ratios):10.4f}" if ratios else f"{'-':>10}"
        low = f"{min(ratios):10.4f}" if ratios else f"{'-':>10}"
        if ratios and size <= 10:
            worst_small.extend(ratios)
        print(
            f"{size:>8} {len(times):>5} {1000 * statistics.fmean(times):12.1f}"
            f" {1000 * max(times):8.1f} {avg} {low} {len(ratios):>10}"
        )
        if size == 1000:
            dense = dense_structure(1000)
            start = time.perf_counter()
            best = schedule(dense, Criteria(quality=1.0)).best
            dense_time = time.perf_counter() - start
            assert best is not None and len(best.elements) == 1000
            worst = max(*times, dense_time)
            print(
                f"1,000 methods: random worst {max(times):.3f} s; every method scheduled"
                f" {dense_time:.3f} s; {worst / 2.0:.2f} of the 2 s target"
            )
    if worst_small:
        print(
            f"up to 10 methods: ratio to optimal avg {statistics.fmean(worst_small):.4f}"
            f" (target >= 0.98), min {min(worst_small):.4f} (target >= 0.9)"
        )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="5,8,10,50,100,500,1000")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--exhaustive-up-to", type=int, default=10)
    args = parser.parse_args()
    main(Config(tuple(int(s) for s in args.sizes.split(",")), args.seeds, args.exhaustive_up_to))
