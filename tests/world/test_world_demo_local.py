"""The paper's demo in one process on a virtual clock (agents, body, local world)."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from scenarios.commrec import DEFAULT_SCENARIO, DemoConfig, nearest, run


def test_nearest_picks_the_smallest_euclidean_distance() -> None:
    assert nearest((740.0, 200.0), [[120, 340], [520, 260], [300, 60]]) == [520.0, 260.0]
    assert nearest((0.0, 0.0), [[5, 5], [-1, 0], [0, 1]]) == [-1.0, 0.0]


async def test_demo_meets_at_the_destination_in_one_process(tmp_path: Path) -> None:
    gif = tmp_path / "demo.gif"
    assert await run(DemoConfig(DEFAULT_SCENARIO, render=gif))
    with Image.open(gif) as image:
        assert getattr(image, "n_frames", 1) > 10
