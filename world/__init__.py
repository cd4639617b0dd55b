"""The world process: pymunk physics behind each agent's perspective layer.

Pure parts (no I/O): :mod:`world.scenario` (TOML models), :mod:`world.physics` (the
one owner of the space), :mod:`world.perspective` (who senses whom, who reaches
whom), :mod:`world.radio` (the comm-range, loss and latency model),
:mod:`world.recorder` (record and replay). Adapters at the edge are imported
explicitly and never by the pure parts: :mod:`world.render` (Pillow frames and
GIFs) and the zenoh side.
"""

from world._exceptions import ActionError, RecordingError, ScenarioError, WorldError
from world.actions import Act, Action, MoveTo, SetVelocity, Stop, decode_action, encode_action
from world.perspective import (
    CommGraph,
    Pairs,
    Percept,
    Perception,
    SeenAgent,
    SeenObject,
    comm_graph,
    decode_percept,
    encode_percept,
    in_comm_range,
    pairs_within,
    pairs_within_naive,
    perceive_all,
)
from world.physics import Physics, goal_reached
from world.radio import MessageRecord, Outcome, Radio
from world.recorder import Recorder, Recording, load_recording, replay
from world.scenario import Scenario, load_scenario, parse_scenario
from world.snapshot import Snapshot

__all__ = [
    "Act",
    "Action",
    "ActionError",
    "CommGraph",
    "MessageRecord",
    "MoveTo",
    "Outcome",
    "Pairs",
    "Percept",
    "Perception",
    "Physics",
    "Radio",
    "Recorder",
    "Recording",
    "RecordingError",
    "Scenario",
    "ScenarioError",
    "SeenAgent",
    "SeenObject",
    "SetVelocity",
    "Snapshot",
    "Stop",
    "WorldError",
    "comm_graph",
    "decode_action",
    "decode_percept",
    "encode_action",
    "encode_percept",
    "goal_reached",
    "in_comm_range",
    "load_recording",
    "load_scenario",
    "pairs_within",
    "pairs_within_naive",
    "parse_scenario",
    "perceive_all",
    "replay",
]
