"""The renderer draws the paper's colours where the bodies are."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from PIL import Image

from world import Scenario, Snapshot
from world.radio import MessageRecord, Outcome
from world.render import BOX, DELIVERED, DROPPED, PERIMETER, VELOCITY, Renderer, write_gif


def _snapshot(scenario: Scenario, shift: float = 0.0) -> Snapshot:
    # commAgent at (200, 200) heading up (pi/2) moving right at 40 m/s; recAgent idle.
    return Snapshot(
        step=10,
        time=0.2,
        agents=("commAgent", "recAgent"),
        positions=np.array([[200.0 + shift, 200.0], [600.0, 200.0]]),
        velocities=np.array([[40.0, 0.0], [0.0, 0.0]]),
        angles=np.array([math.pi / 2, 0.0]),
        radii=np.array([10.0, 10.0]),
        sensor_radii=np.array([60.0, 80.0]),
        comm_radii=np.array([300.0, 300.0]),
        objects=("destination",),
        object_kinds=("marker",),
        object_positions=np.array([[400.0, 200.0]]),
        object_radii=np.array([8.0]),
    )


def _px(image: Image.Image, x: float, y: float) -> tuple[int, int, int]:
    value = image.getpixel((round(x), round(y)))
    assert isinstance(value, tuple)
    return (int(value[0]), int(value[1]), int(value[2]))


def test_frame_has_the_described_colours_where_the_bodies_are(two_agents: Scenario) -> None:
    renderer = Renderer(two_agents)
    image = renderer.frame(_snapshot(two_agents))
    cx, cy = renderer.to_pixel(200.0, 200.0)  # (200, 200) in a 400-high arena
    assert _px(image, cx - 10, cy) == PERIMETER  # white perimeter, left edge
    assert _px(image, cx, cy - 5) == (60, 160, 255)  # orientation line (up) in body colour
    assert _px(image, cx + 15, cy) == VELOCITY  # red velocity line beyond the body
    assert _px(image, cx + 12, cy - 12) == BOX  # magenta bounding box corner
    assert _px(image, cx + 19, cy) == VELOCITY  # 40 m/s x 0.5 s = 20 px long
    assert _px(image, cx + 25, cy) != VELOCITY
    ox, oy = renderer.to_pixel(400.0, 200.0)
    assert _px(image, ox, oy) == (255, 210, 60)  # the static marker


def test_toggles_and_message_arrows(two_agents: Scenario) -> None:
    from world.render import RenderOptions

    plain = Renderer(two_agents, RenderOptions(velocities=False, boxes=False))
    snap = _snapshot(two_agents)
    sent = MessageRecord(8, "commAgent", "recAgent", "cfp", Outcome.DELIVERED, 8)
    dropped = MessageRecord(9, "recAgent", "commAgent", "propose", Outcome.OUT_OF_RANGE, None)
    image = plain.frame(snap, [sent])
    cx, cy = plain.to_pixel(200.0, 200.0)
    assert _px(image, cx + 12, cy - 12) != BOX
    assert _px(image, cx + 15, cy) == DELIVERED  # the arrow runs along y = 200 instead
    cross = plain.frame(snap, [dropped])
    mx, my = plain.to_pixel(400.0, 200.0)
    assert _px(cross, mx + 5, my + 5) == DROPPED  # the cross at the arrow's middle
    stale = plain.frame(snap, [MessageRecord(-100, "commAgent", "recAgent", "cfp",
                                             Outcome.DELIVERED, 0)])  # fmt: skip
    assert _px(stale, cx + 15, cy) != DELIVERED


def test_gif_has_every_frame(tmp_path: Path, two_agents: Scenario) -> None:
    renderer = Renderer(two_agents)
    frames = [renderer.frame(_snapshot(two_agents, shift=10.0 * k)) for k in range(3)]
    path = tmp_path / "run.gif"
    assert write_gif(frames, path, fps=10) == 3
    with Image.open(path) as gif:
        assert getattr(gif, "n_frames", 1) == 3 and gif.size == (800, 400)
