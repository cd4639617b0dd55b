"""Actions an agent asks its body to perform, as immutable values with a wire codec.

The world queues actions and applies them between physics steps in the order they
arrived; an action never touches the space directly. The codec is JSON because the
actions cross process boundaries (as the content of a body-command ACL message)
and the recording file.

>>> decode_action(encode_action(MoveTo((3.0, 4.0))))
MoveTo(target=(3.0, 4.0))
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from world._exceptions import ActionError

__all__ = [
    "Act",
    "Action",
    "Command",
    "MoveTo",
    "Ready",
    "SetVelocity",
    "Stop",
    "action_from_dict",
    "action_to_dict",
    "decode_action",
    "decode_command",
    "encode_action",
    "encode_command",
]


@dataclass(frozen=True, slots=True)
class MoveTo:
    """Steer towards ``target`` at up to the body's maximum speed and stop there."""

    target: tuple[float, float]


@dataclass(frozen=True, slots=True)
class SetVelocity:
    """Hold ``velocity`` (clamped to the body's maximum speed) until told otherwise."""

    velocity: tuple[float, float]


@dataclass(frozen=True, slots=True)
class Stop:
    """Brake to a standstill with the body's maximum force."""


@dataclass(frozen=True, slots=True)
class Act:
    """A scenario-defined action ``name`` (pick up, clear...) on object ``target``."""

    name: str
    target: str


Action = MoveTo | SetVelocity | Stop | Act
"""Every action a body accepts."""


@dataclass(frozen=True, slots=True)
class Ready:
    """Step-synchronous mode: the agent is done thinking about the percept of ``step``.

    Not an action: the world uses it only to end a cycle's think time early.
    """

    step: int


Command = Action | Ready
"""What a body sends the world: an action, or a :class:`Ready`."""


def action_to_dict(action: Action) -> dict[str, object]:
    """Return the JSON-ready form of ``action``."""
    match action:
        case MoveTo(target=(x, y)):
            return {"type": "move_to", "target": [x, y]}
        case SetVelocity(velocity=(x, y)):
            return {"type": "set_velocity", "velocity": [x, y]}
        case Stop():
            return {"type": "stop"}
        case Act(name=name, target=target):
            return {"type": "act", "name": name, "target": target}


def action_from_dict(data: object) -> Action:
    """Validate and build an action from its JSON form.

    Raises:
        ActionError: naming the field that is missing or of the wrong type.
    """
    if not isinstance(data, dict):
        raise ActionError(f"action: expected an object, got {type(data).__name__}")
    kind = data.get("type")
    if kind == "move_to":
        return MoveTo(_vec(data, "target"))
    if kind == "set_velocity":
        return SetVelocity(_vec(data, "velocity"))
    if kind == "stop":
        return Stop()
    if kind == "act":
        name, target = data.get("name"), data.get("target")
        if not isinstance(name, str) or not isinstance(target, str):
            raise ActionError("action.name and action.target: expected strings")
        return Act(name, target)
    raise ActionError(f"action.type: expected move_to, set_velocity, stop or act, got {kind!r}")


def encode_action(action: Action) -> bytes:
    """Encode ``action`` for the wire."""
    return json.dumps(action_to_dict(action)).encode()


def encode_command(command: Command) -> bytes:
    """Encode an action or a :class:`Ready` for the world."""
    if isinstance(command, Ready):
        return json.dumps({"type": "ready", "step": command.step}).encode()
    return encode_action(command)


def decode_command(payload: bytes) -> Command:
    """Decode a command from untrusted bytes.

    Raises:
        ActionError: the bytes are not JSON or not a valid command.
    """
    try:
        data = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ActionError(f"command: not JSON ({exc})") from exc
    if isinstance(data, dict) and data.get("type") == "ready":
        step = data.get("step")
        if not isinstance(step, int) or isinstance(step, bool):
            raise ActionError(f"command.step: expected an integer, got {step!r}")
        return Ready(step)
    return action_from_dict(data)


def decode_action(payload: bytes) -> Action:
    """Decode an action from untrusted bytes.

    Raises:
        ActionError: the bytes are not JSON or not a valid action.
    """
    try:
        data = json.loads(payload)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ActionError(f"action: not JSON ({exc})") from exc
    return action_from_dict(data)


def _vec(data: dict[str, object], key: str) -> tuple[float, float]:
    value = data.get(key)
    if (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    ):
        x, y = value
        assert isinstance(x, int | float) and isinstance(y, int | float)
        return (float(x), float(y))
    raise ActionError(f"action.{key}: expected [x, y] numbers, got {value!r}")
