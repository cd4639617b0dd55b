"""Recording a run to a file, reading it back, and replaying it from the start.

A recording is JSON Lines: one ``header`` (the scenario text, seed, dt), then in
step order ``input`` (an action and the step it was submitted before), ``frame``
(world state), ``message`` (a routing decision) and finally ``end`` (the summary).

Reproducibility means replay from the start, never resuming a copied space: the
header and the input log are enough for :func:`replay` to recompute every frame
bit for bit (JSON floats round-trip exactly), which the tests check.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import IO, final

import numpy as np

from world._exceptions import ActionError, RecordingError, ScenarioError
from world.actions import Action, action_from_dict, action_to_dict
from world.physics import Physics
from world.radio import MessageRecord, Outcome
from world.scenario import Scenario, parse_scenario
from world.snapshot import Snapshot

__all__ = ["FORMAT_VERSION", "Recorder", "Recording", "load_recording", "replay"]

FORMAT_VERSION = 1
"""Version of the recording format written by :class:`Recorder`."""


@final
class Recorder:
    """Appends the records of one run to a file it owns.

    Use as a context manager (or call :meth:`close`); records are flushed on close,
    so an interrupted run still leaves a readable prefix.
    """

    def __init__(self, path: Path | str, *, scenario_text: str, seed: int, dt: float) -> None:
        self.path = Path(path)
        self._file: IO[str] = self.path.open("w", encoding="utf-8")
        self._write({"kind": "header", "version": FORMAT_VERSION, "scenario": scenario_text,
                     "seed": seed, "dt": dt})  # fmt: skip

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def input(self, step: int, agent: str, action: Action) -> None:
        """Record that ``agent`` submitted ``action`` before physics step ``step``."""
        self._write({"kind": "input", "step": step, "agent": agent,
                     "action": action_to_dict(action)})  # fmt: skip

    def frame(self, snapshot: Snapshot) -> None:
        """Record the world state of ``snapshot``."""
        self._write(
            {
                "kind": "frame",
                "step": snapshot.step,
                "time": snapshot.time,
                "positions": snapshot.positions.tolist(),
                "velocities": snapshot.velocities.tolist(),
                "angles": snapshot.angles.tolist(),
                "objects": [
                    [name, kind, pos[0], pos[1], radius]
                    for name, kind, pos, radius in zip(
                        snapshot.objects,
                        snapshot.object_kinds,
                        snapshot.object_positions.tolist(),
                        snapshot.object_radii.tolist(),
                        strict=True,
                    )
                ],
            }
        )

    def message(self, record: MessageRecord) -> None:
        """Record one routing decision."""
        self._write(
            {
                "kind": "message",
                "step": record.step,
                "sender": record.sender,
                "receiver": record.receiver,
                "performative": record.performative,
                "outcome": record.outcome.value,
                "deliver_step": record.deliver_step,
            }
        )

    def end(self, summary: dict[str, object]) -> None:
        """Record the end of the run with a JSON-ready ``summary``."""
        self._write({"kind": "end", "summary": summary})

    def close(self) -> None:
        """Flush and close the file; safe to call twice."""
        if not self._file.closed:
            self._file.close()

    def _write(self, record: dict[str, object]) -> None:
        self._file.write(json.dumps(record) + "\n")


@dataclass(frozen=True, slots=True, eq=False)
class Recording:
    """A run read back from a file.

    Attributes:
        scenario_text: The scenario TOML the run used.
        scenario: It, parsed.
        seed: The run's seed.
        dt: The run's fixed step.
        inputs: (step, agent, action) in submission order.
        frames: Recorded world states, in step order.
        messages: Routing decisions, in send order.
        summary: The end record's summary (empty if the run was cut short).
    """

    scenario_text: str
    scenario: Scenario
    seed: int
    dt: float
    inputs: tuple[tuple[int, str, Action], ...]
    frames: tuple[Snapshot, ...]
    messages: tuple[MessageRecord, ...]
    summary: dict[str, object] = field(default_factory=dict)


def load_recording(path: Path | str) -> Recording:
    """Read a recording written by :class:`Recorder`.

    Raises:
        RecordingError: naming the line and what was expected.
    """
    file = Path(path)
    try:
        lines = file.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise RecordingError(str(file), 0, f"cannot read: {exc.strerror}") from exc
    if not lines:
        raise RecordingError(str(file), 0, "empty file, expected a header record")
    header = _record(file, 1, lines[0])
    if header.get("kind") != "header" or header.get("version") != FORMAT_VERSION:
        raise RecordingError(str(file), 1, f"expected a version {FORMAT_VERSION} header")
    try:
        text = str(header["scenario"])
        scenario = parse_scenario(text, path=f"{file} (embedded scenario)")
        seed, dt = _int(header["seed"]), _float(header["dt"])
    except (KeyError, TypeError, ValueError, ScenarioError) as exc:
        raise RecordingError(str(file), 1, f"bad header: {exc}") from exc
    agents = tuple(a.name for a in scenario.agents)
    spec = {a.name: a for a in scenario.agents}
    radii = np.array([spec[a].radius for a in agents], float).reshape(len(agents))
    sensors = np.array([spec[a].sensor_radius for a in agents], float).reshape(len(agents))
    comms = np.array([spec[a].comm_radius for a in agents], float).reshape(len(agents))
    inputs: list[tuple[int, str, Action]] = []
    frames: list[Snapshot] = []
    messages: list[MessageRecord] = []
    summary: dict[str, object] = {}
    for number, line in enumerate(lines[1:], start=2):
        record = _record(file, number, line)
        try:
            kind = record["kind"]
            if kind == "input":
                inputs.append(
                    (_int(record["step"]), str(record["agent"]), action_from_dict(record["action"]))
                )
            elif kind == "frame":
                objects = [_list(o) for o in _list(record["objects"])]
                n, m = len(agents), len(objects)
                frames.append(
                    Snapshot(
                        step=_int(record["step"]),
                        time=_float(record["time"]),
                        agents=agents,
                        positions=np.array(record["positions"], float).reshape(n, 2),
                        velocities=np.array(record["velocities"], float).reshape(n, 2),
                        angles=np.array(record["angles"], float).reshape(n),
                        radii=radii,
                        sensor_radii=sensors,
                        comm_radii=comms,
                        objects=tuple(str(o[0]) for o in objects),
                        object_kinds=tuple(str(o[1]) for o in objects),
                        object_positions=np.array([o[2:4] for o in objects], float).reshape(m, 2),
                        object_radii=np.array([o[4] for o in objects], float).reshape(m),
                    )
                )
            elif kind == "message":
                deliver = record["deliver_step"]
                messages.append(
                    MessageRecord(
                        _int(record["step"]),
                        str(record["sender"]),
                        str(record["receiver"]),
                        str(record["performative"]),
                        Outcome(str(record["outcome"])),
                        None if deliver is None else _int(deliver),
                    )
                )
            elif kind == "end":
                value = record["summary"]
                if not isinstance(value, dict):
                    raise TypeError("summary: expected an object")
                summary = value
            else:
                raise ValueError(f"unknown record kind {kind!r}")
        except (KeyError, TypeError, ValueError, IndexError, ActionError) as exc:
            raise RecordingError(
                str(file), number, f"bad {record.get('kind')} record: {exc}"
            ) from exc
    return Recording(
        text, scenario, seed, dt, tuple(inputs), tuple(frames), tuple(messages), summary
    )


def replay(recording: Recording, *, steps: int | None = None) -> Iterator[Snapshot]:
    """Re-simulate a recording from the start, yielding the snapshot after each step.

    The first snapshot is step 0, before any step. Inputs are submitted before the
    step they were recorded for, in recorded order. ``steps`` defaults to the last
    recorded frame's step.
    """
    physics = Physics(recording.scenario)
    last = steps if steps is not None else (recording.frames[-1].step if recording.frames else 0)
    pending = list(recording.inputs)
    cursor = 0
    yield physics.snapshot()
    while physics.steps < last:
        while cursor < len(pending) and pending[cursor][0] <= physics.steps:
            _, agent, action = pending[cursor]
            physics.submit(agent, action)
            cursor += 1
        physics.step()
        yield physics.snapshot()


def _record(file: Path, number: int, line: str) -> dict[str, object]:
    try:
        record = json.loads(line)
    except json.JSONDecodeError as exc:
        raise RecordingError(str(file), number, f"not JSON: {exc.msg}") from exc
    if not isinstance(record, dict):
        raise RecordingError(str(file), number, "expected a JSON object")
    return record


def _int(value: object) -> int:
    if isinstance(value, int) and not isinstance(value, bool):
        return value
    raise TypeError(f"expected an integer, got {value!r}")


def _float(value: object) -> float:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    raise TypeError(f"expected a number, got {value!r}")


def _list(value: object) -> list[object]:
    if isinstance(value, list):
        return value
    raise TypeError(f"expected a list, got {type(value).__name__}")
