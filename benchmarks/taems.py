"""Parse and evaluate a generated TAEMS structure of 10,000 methods (issue 5).

Prints the time to parse the TTAEMS text, to print it back, and to evaluate a full
schedule (every method, four agents, each running its methods back to back), and
each time's ratio to the issue's target of 1 s.

Run: ``.venv/bin/python benchmarks/taems.py [--methods N]`` (or ``-m benchmarks.taems``
from the repository root).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from collections.abc import Callable
from pathlib import Path

if __name__ == "__main__" and not __package__:
    # Run as a script, this file's directory comes first on sys.path and this file
    # would shadow the ``taems`` package: look in the repository root instead.
    sys.path[0] = str(Path(__file__).resolve().parents[1])

import taems  # noqa: E402

TARGET_SECONDS = 1.0
QAFS = ("q_sum", "q_max", "q_min", "q_sum_all", "q_seq_sum", "q_exactly_one", "q_last")


def generate(methods: int, rng: random.Random, *, agents: int = 4) -> tuple[str, list[str]]:
    """TTAEMS text of a two-level tree with ``methods`` leaves, plus the method labels.

    Each method has two outcomes with two-point quality and duration distributions;
    every 10th method enables the next one and every 25th facilitates its successor.
    """
    per_task = 50
    lines: list[str] = []
    labels = [f"M{i}" for i in range(methods)]
    tasks = [f"T{j}" for j in range(0, methods, per_task)]
    lines.append(
        f"(spec_task_group (label Root) (agent A0) (subtasks {' '.join(tasks)}) (qaf q_sum))"
    )
    for j, name in enumerate(tasks):
        children = labels[j * per_task : (j + 1) * per_task]
        qaf = QAFS[j % len(QAFS)]
        lines.append(
            f"(spec_task (label {name}) (agent A{j % agents}) (subtasks {' '.join(children)})"
            f" (qaf {qaf}))"
        )
    for i, label in enumerate(labels):
        q = rng.randint(1, 20)
        d = rng.randint(1, 5)
        c = rng.randint(1, 5)
        agent = f"A{(i // per_task) % agents}"
        deadline = f" (deadline {rng.randint(methods // 4, methods)})" if i % 7 == 0 else ""
        lines.append(
            f"(spec_method (label {label}) (agent {agent}){deadline} (outcomes"
            f" (good (density 0.8) (quality_distribution {q} 0.6 {q + 2} 0.4)"
            f" (duration_distribution {d} 0.5 {d + 1} 0.5) (cost_distribution {c} 1.0))"
            f" (bad (density 0.2) (quality_distribution 0 1.0)"
            f" (duration_distribution {d + 2} 1.0) (cost_distribution {c} 1.0))))"
        )
    for i in range(0, methods - 1, 10):
        lines.append(f"(spec_enables (label e{i}) (from M{i}) (to M{i + 1}))")
    for i in range(5, methods - 1, 25):
        lines.append(
            f"(spec_facilitates (label f{i}) (from M{i}) (to M{i + 1})"
            " (quality_power 0.2 1.0) (duration_power 0.1 1.0))"
        )
    return "\n".join(lines) + "\n", labels


def full_schedule(structure: taems.Structure, labels: list[str]) -> list[tuple[str, float]]:
    """Every method, each agent's back to back by expected duration."""
    clock: dict[str, float] = {}
    schedule = []
    for label in labels:
        method = structure.method(label)
        start = clock.get(method.agent, 0.0)
        schedule.append((label, start))
        clock[method.agent] = start + method.duration.expected
    return schedule


def _timed(repeat: int, action: Callable[[], object]) -> tuple[float, float]:
    """(best wall time, best CPU time) of ``repeat`` runs.

    The machine is shared by several engineers, so the best run is the figure least
    disturbed by other work, and CPU time is shown beside wall time.
    """
    walls, cpus = [], []
    for _ in range(repeat):
        began, began_cpu = time.perf_counter(), time.process_time()
        action()
        walls.append(time.perf_counter() - began)
        cpus.append(time.process_time() - began_cpu)
    return min(walls), min(cpus)


def main(methods: int, seed: int, repeat: int) -> None:
    """Run the benchmark and print the figures."""
    text, labels = generate(methods, random.Random(seed))
    structure = taems.loads(text)
    assert taems.loads(taems.dumps(structure)) == structure
    schedule = full_schedule(structure, labels)
    result = taems.evaluate(structure, schedule)
    parse = _timed(repeat, lambda: taems.loads(text))
    printing = _timed(repeat, lambda: taems.dumps(structure))
    fresh = [taems.loads(text) for _ in range(repeat)]
    cold = _timed(repeat, lambda: taems.evaluate(fresh.pop(), schedule))
    warm = _timed(repeat, lambda: taems.evaluate(structure, schedule))
    # What a scheduler does many times: a short candidate schedule on the big structure.
    short = schedule[:: max(1, len(schedule) // 10)][:10]
    candidate = _timed(repeat, lambda: [taems.evaluate(structure, short) for _ in range(100)])
    print(f"methods: {methods}, text: {len(text) / 1e6:.1f} MB, best of {repeat} runs")
    for name, (best, cpu) in (
        ("parse (loads, validated)", parse),
        ("print (dumps)", printing),
        ("evaluate, fresh structure", cold),
        ("evaluate, structure reused", warm),
    ):
        print(
            f"{name:28s} wall {best:.3f} s, cpu {cpu:.3f} s"
            f"  ratio of best to the 1 s target: {best / TARGET_SECONDS:.2f}"
        )
    print(
        f"evaluate a 10-method schedule on the same structure: "
        f"{candidate[0] * 10:.2f} ms wall, {candidate[1] * 10:.2f} ms cpu (best of {repeat}x100)"
    )
    print(
        f"  E[Q] {result.expected_quality:.1f}  E[C] {result.expected_cost:.1f}"
        f"  E[D] {result.expected_duration:.1f}  finish support {len(result.finish)} points"
    )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--methods", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    main(args.methods, args.seed, args.repeat)
