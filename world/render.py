"""Headless rendering of world snapshots to PNG frames and animated GIFs (Pillow).

The look follows the paper's simulator: each body is a circle with a white
perimeter, an orientation line in the body's colour from its centre, a red velocity
line scaled by speed, and a magenta bounding box; sensor and comm ranges are faint
circles; static objects are filled discs; a message is an arrow from sender to
receiver while it is fresh, cyan when delivered and orange with a cross at its
middle when dropped. Velocities, boxes and ranges can be switched off.

World y points up; image y points down, so rows are flipped.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import final

from PIL import Image, ImageColor, ImageDraw

from world.radio import MessageRecord
from world.recorder import Recording
from world.scenario import Scenario
from world.snapshot import Snapshot

__all__ = [
    "BACKGROUND",
    "BOX",
    "DELIVERED",
    "DROPPED",
    "PERIMETER",
    "VELOCITY",
    "RenderOptions",
    "Renderer",
    "render_recording",
    "write_gif",
]

Colour = tuple[int, int, int]
BACKGROUND: Colour = (18, 18, 28)
PERIMETER: Colour = (255, 255, 255)
VELOCITY: Colour = (255, 0, 0)
BOX: Colour = (255, 0, 255)
DELIVERED: Colour = (0, 220, 255)
DROPPED: Colour = (255, 140, 0)
_WALL: Colour = (110, 110, 120)
_OBSTACLE: Colour = (90, 90, 100)


@dataclass(frozen=True, slots=True)
class RenderOptions:
    """What to draw and how big.

    Attributes:
        scale: Pixels per world unit.
        velocities: Draw red velocity lines.
        boxes: Draw magenta bounding boxes.
        ranges: Draw faint sensor and comm circles.
        velocity_scale: Seconds of travel the velocity line shows (length = speed × this).
        message_steps: Steps a message arrow stays on screen after it is sent.
    """

    scale: float = 1.0
    velocities: bool = True
    boxes: bool = True
    ranges: bool = True
    velocity_scale: float = 0.5
    message_steps: int = 30


@final
class Renderer:
    """Draws snapshots of one scenario; holds only the scenario's static look."""

    def __init__(self, scenario: Scenario, options: RenderOptions | None = None) -> None:
        self.options = options if options is not None else RenderOptions()
        self._scenario = scenario
        self._colours = {a.name: _rgb(a.colour) for a in scenario.agents}
        self._object_colours = {o.name: _rgb(o.colour) for o in scenario.objects}
        self.size = (
            max(1, round(scenario.arena.width * self.options.scale)),
            max(1, round(scenario.arena.height * self.options.scale)),
        )

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        """Map world coordinates to image coordinates."""
        s = self.options.scale
        return (x * s, (self._scenario.arena.height - y) * s)

    def frame(self, snapshot: Snapshot, messages: Sequence[MessageRecord] = ()) -> Image.Image:
        """Draw ``snapshot`` with the arrows of ``messages`` sent recently."""
        image = Image.new("RGB", self.size, BACKGROUND)
        draw = ImageDraw.Draw(image)
        s = self.options.scale
        self._draw_static(draw)
        for name, pos, radius in zip(
            snapshot.objects,
            snapshot.object_positions.tolist(),
            snapshot.object_radii.tolist(),
            strict=True,
        ):
            colour = self._object_colours.get(name, (255, 210, 60))
            self._disc(draw, pos, radius, fill=colour)
        positions = snapshot.positions.tolist()
        if self.options.ranges:
            for i, name in enumerate(snapshot.agents):
                colour = self._colours.get(name, PERIMETER)
                self._circle(
                    draw, positions[i], float(snapshot.comm_radii[i]), _faint(colour, 0.18)
                )
                self._circle(
                    draw, positions[i], float(snapshot.sensor_radii[i]), _faint(colour, 0.4)
                )
        for i, name in enumerate(snapshot.agents):
            colour = self._colours.get(name, PERIMETER)
            x, y = positions[i]
            radius = float(snapshot.radii[i])
            cx, cy = self.to_pixel(x, y)
            r = radius * s
            if self.options.boxes:
                draw.rectangle((cx - r - 2, cy - r - 2, cx + r + 2, cy + r + 2), outline=BOX)
            draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=_faint(colour, 0.25),
                         outline=PERIMETER, width=max(1, round(s)))  # fmt: skip
            angle = float(snapshot.angles[i])
            tip = (cx + (r - 1) * math.cos(angle), cy - (r - 1) * math.sin(angle))
            draw.line((cx, cy, *tip), fill=colour, width=max(1, round(s)))
            if self.options.velocities:
                vx, vy = snapshot.velocities[i].tolist()
                k = self.options.velocity_scale * s
                if vx * vx + vy * vy > 1e-12:
                    draw.line((cx, cy, cx + vx * k, cy - vy * k), fill=VELOCITY, width=1)
        self._draw_messages(draw, snapshot, messages)
        return image

    def _draw_static(self, draw: ImageDraw.ImageDraw) -> None:
        w, h = self.size
        if self._scenario.arena.walls:
            draw.rectangle((0, 0, w - 1, h - 1), outline=_WALL)
        for obstacle in self._scenario.obstacles:
            if obstacle.shape == "circle":
                self._disc(draw, obstacle.position, obstacle.radius, fill=_OBSTACLE)
            else:
                x, y = obstacle.position
                sx, sy = obstacle.size[0] / 2, obstacle.size[1] / 2
                left, top = self.to_pixel(x - sx, y + sy)
                right, bottom = self.to_pixel(x + sx, y - sy)
                draw.rectangle((left, top, right, bottom), fill=_OBSTACLE)

    def _draw_messages(
        self, draw: ImageDraw.ImageDraw, snapshot: Snapshot, messages: Sequence[MessageRecord]
    ) -> None:
        rows = {name: i for i, name in enumerate(snapshot.agents)}
        for record in messages:
            age = snapshot.step - record.step
            if not 0 <= age <= self.options.message_steps:
                continue
            if record.sender not in rows or record.receiver not in rows:
                continue
            i, j = rows[record.sender], rows[record.receiver]
            a, b = _shorten(
                self.to_pixel(*snapshot.positions[i].tolist()),
                self.to_pixel(*snapshot.positions[j].tolist()),
                float(snapshot.radii[i]) * self.options.scale + 2,
                float(snapshot.radii[j]) * self.options.scale + 2,
            )
            colour = DELIVERED if record.outcome.arrives else DROPPED
            _arrow(draw, a, b, colour)
            if not record.outcome.arrives:
                mx, my = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
                draw.line((mx - 6, my - 6, mx + 6, my + 6), fill=colour, width=2)
                draw.line((mx - 6, my + 6, mx + 6, my - 6), fill=colour, width=2)

    def _circle(
        self, draw: ImageDraw.ImageDraw, pos: Sequence[float], radius: float, colour: Colour
    ) -> None:
        cx, cy = self.to_pixel(pos[0], pos[1])
        r = radius * self.options.scale
        if r >= 1:
            draw.ellipse((cx - r, cy - r, cx + r, cy + r), outline=colour)

    def _disc(
        self, draw: ImageDraw.ImageDraw, pos: Sequence[float], radius: float, fill: Colour
    ) -> None:
        cx, cy = self.to_pixel(pos[0], pos[1])
        r = max(1.0, radius * self.options.scale)
        draw.ellipse((cx - r, cy - r, cx + r, cy + r), fill=fill)


def render_recording(
    recording: Recording,
    gif: Path | str,
    *,
    options: RenderOptions | None = None,
    every: int = 1,
    png_dir: Path | str | None = None,
) -> int:
    """Render every ``every``-th recorded frame to ``gif`` (and PNGs in ``png_dir``).

    Message arrows come from the recording's traffic. Returns the frame count.
    """
    renderer = Renderer(recording.scenario, options)
    images = []
    for k, snapshot in enumerate(recording.frames):
        if k % max(1, every) and k != len(recording.frames) - 1:
            continue
        image = renderer.frame(snapshot, recording.messages)
        if png_dir is not None:
            folder = Path(png_dir)
            folder.mkdir(parents=True, exist_ok=True)
            image.save(folder / f"frame_{snapshot.step:06d}.png")
        images.append(image)
    fps = 1 / (recording.dt * max(1, every))
    return write_gif(images, gif, fps=fps)


def write_gif(frames: Iterable[Image.Image], path: Path | str, *, fps: float = 30.0) -> int:
    """Write ``frames`` as a looping animated GIF at ``fps``; return the frame count.

    Raises:
        ValueError: there are no frames.
    """
    images = list(frames)
    if not images:
        raise ValueError("write_gif: no frames to write")
    images[0].save(
        Path(path),
        save_all=True,
        append_images=images[1:],
        duration=max(20, round(1000 / fps)),
        loop=0,
        optimize=False,
    )
    return len(images)


def _arrow(
    draw: ImageDraw.ImageDraw, a: tuple[float, float], b: tuple[float, float], colour: Colour
) -> None:
    draw.line((*a, *b), fill=colour, width=2)
    angle = math.atan2(b[1] - a[1], b[0] - a[0])
    for side in (-0.4, 0.4):
        tip = (b[0] - 12 * math.cos(angle + side), b[1] - 12 * math.sin(angle + side))
        draw.line((*b, *tip), fill=colour, width=2)


def _shorten(
    a: tuple[float, float], b: tuple[float, float], cut_a: float, cut_b: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The segment a-b with ``cut_a`` and ``cut_b`` pixels taken off its ends."""
    length = math.hypot(b[0] - a[0], b[1] - a[1])
    if length <= cut_a + cut_b:
        return a, b
    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
    return (a[0] + ux * cut_a, a[1] + uy * cut_a), (b[0] - ux * cut_b, b[1] - uy * cut_b)


def _rgb(colour: str) -> Colour:
    r, g, b = ImageColor.getrgb(colour)[:3]
    return (r, g, b)


def _faint(colour: Colour, strength: float) -> Colour:
    r, g, b = (round(bg + (c - bg) * strength) for c, bg in zip(colour, BACKGROUND, strict=True))
    return (r, g, b)
