"""The world process: pymunk physics behind each agent's perspective layer.

Pure parts (no I/O): :mod:`world.scenario` (TOML models), :mod:`world.physics` (the
one owner of the space), :mod:`world.perspective` (who senses whom, who reaches
whom), :mod:`world.recorder` (record and replay), :mod:`world.render` (Pillow
frames and GIFs). The zenoh side lives in adapter modules that the pure parts never
import.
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
from world.scenario import Scenario, load_scenario, parse_scenario
from world.snapshot import Snapshot

__all__ = [
    "Act",
    "Action",
    "ActionError",
    "CommGraph",
    "MoveTo",
    "Pairs",
    "Percept",
    "Perception",
    "Physics",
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
    "load_scenario",
    "pairs_within",
    "pairs_within_naive",
    "parse_scenario",
    "perceive_all",
]
