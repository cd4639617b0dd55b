"""The scheduler on the shared TAEMS corpus, and on the benchmark's random structures."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import taems
from scheduler import Criteria, Element, schedule
from tests.scheduler.structures import group, method
from tests.scheduler.validator import problems
from tests.taems.corpus import Case, cases

QUALITY = Criteria(quality=1.0)
BENCHMARK = Path(__file__).parents[2] / "benchmarks" / "scheduler.py"


@pytest.mark.parametrize("case", cases(), ids=lambda c: c.name)
def test_the_best_schedule_earns_at_least_the_corpus_schedule(case: Case) -> None:
    structure = case.structure
    agent = structure.node(case.root).agent if case.root is not None else None
    known = taems.evaluate(
        structure, case.schedule, commitments=case.commitments, root=case.root
    ).expected_quality
    best = schedule(structure, QUALITY, agent=agent, commitments=case.commitments).best
    assert best is not None
    assert best.quality >= known - 1e-9
    assert problems(structure, best, agent=agent) == []
    # The figures a schedule reports are taems.evaluate's for its elements.
    again = taems.evaluate(
        structure,
        [(e.method, e.start) for e in best.elements],
        commitments=case.commitments,
        root=case.root,
    )
    assert (best.quality, best.cost, best.finish_time) == (
        again.expected_quality,
        again.expected_cost,
        again.expected_finish,
    )


@pytest.fixture(scope="module")
def benchmark() -> ModuleType:
    spec = importlib.util.spec_from_file_location("scheduler_benchmark", BENCHMARK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("seed", range(8))
def test_the_heuristic_is_within_a_tenth_of_the_optimum_on_small_random_structures(
    benchmark: ModuleType, seed: int
) -> None:
    structure = benchmark.random_structure(6, seed)
    for criteria in benchmark.CRITERIA:
        ratio = benchmark.ratio_to_optimum(structure, criteria)
        assert ratio is not None
        assert ratio >= 0.9


def test_the_benchmark_runs_and_prints_its_figures(
    benchmark: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    benchmark.main(benchmark.Config(sizes=(5,), seeds=2, exhaustive_up_to=5))
    out = capsys.readouterr().out
    assert "ms/schedule" in out
    assert "up to 10 methods: ratio to optimal avg" in out


@settings(max_examples=25, deadline=None)
@given(size=st.integers(min_value=1, max_value=14), seed=st.integers(0, 10_000))
@example(size=11, seed=1)  # the improvement pass once broke a q_seq order here
@example(size=11, seed=552)  # an uncertain duration puts an expected finish past a deadline
def test_every_ranked_schedule_is_a_timeline_and_the_ranking_is_sorted(
    benchmark: ModuleType, size: int, seed: int
) -> None:
    structure = benchmark.random_structure(size, seed)
    criteria = Criteria(quality=0.5, duration=0.4, cost=0.1)
    result = schedule(structure, criteria, now=1.0)
    assert result == schedule(structure, criteria, now=1.0)
    ratings = [s.rating for s in result.ranked]
    assert ratings == sorted(ratings, reverse=True)
    index = structure.index
    for item in result.ranked:
        labels = item.methods
        assert len(set(labels)) == len(labels)
        for before, after in zip(item.elements, item.elements[1:], strict=False):
            assert after.start >= before.finish - 1e-9  # one method at a time
        for element in item.elements:
            est, _ = index.window(element.method)
            assert element.start >= max(1.0, est) - 1e-9
        assert problems(structure, item, agent=None, now=1.0) == []


def test_the_validator_catches_broken_schedules() -> None:
    police = taems.load(Path(__file__).parents[2] / "scenarios" / "police.ttaems")
    best = schedule(police, QUALITY, agent="Police-A").best
    assert best is not None and problems(police, best, agent="Police-A") == []
    broken = {
        "while another method runs": (
            ("Move-To-Blockage", 0.0, 1.0),
            ("Remove-Blockage-Self", 0.5, 10.5),
        ),
        "out of their listed order": (
            ("Remove-Blockage-Self", 0.0, 10.0),
            ("Move-To-Blockage", 10.0, 11.0),
        ),
        "not this agent's to run": (("Help-Remove-Blockage-Team", 0.0, 5.0),),
        "finishes before it starts": (("Move-To-Blockage", 2.0, 1.0),),
    }
    for message, elements in broken.items():
        bad = dataclasses.replace(best, elements=tuple(Element(*e) for e in elements))
        assert any(message in p for p in problems(police, bad, agent="Police-A")), message


def test_the_validator_flags_deadline_misses_only_when_they_are_sure() -> None:
    # Slow takes 1 or 3 (expected 2); Late takes 2 and is due by 4; Sure takes 1, due by 1.
    structure = taems.loads(
        group("q_sum", "Slow", "Late", "Sure") + "(spec_method (label Slow) (agent A) (outcomes"
        " (short (density 0.5) (quality_distribution 1 1) (duration_distribution 1 1)"
        " (cost_distribution 1 1))"
        " (long (density 0.5) (quality_distribution 1 1) (duration_distribution 3 1)"
        " (cost_distribution 1 1))))\n"
        + method("Late", 1, 2, extra="(deadline 4)")
        + method("Sure", 1, 1, extra="(deadline 1)"),
        file="<test>",
    )
    best = schedule(structure, QUALITY).best
    assert best is not None

    def check(*elements: tuple[str, float, float]) -> list[str]:
        timed = tuple(Element(*e) for e in elements)
        return problems(structure, dataclasses.replace(best, elements=timed), agent=None)

    # Certain times: the reported finish is the finish.
    assert check(("Sure", 0.0, 1.0)) == []
    assert any("after its deadline 1" in p for p in check(("Sure", 1.0, 2.0)))
    # Expected finish 4.5 after the deadline, but when Slow is short Late ends at 3.
    assert check(("Slow", 0.0, 2.0), ("Late", 2.5, 4.5)) == []
    # Even at best (Slow short) Sure cannot start before 1, so it misses for sure.
    late = check(("Slow", 0.0, 2.0), ("Sure", 2.0, 3.0))
    assert any("at best, after its deadline 1" in p for p in late)
