"""Shared scenario text for the world tests."""

from __future__ import annotations

import pytest

from world.scenario import Scenario, parse_scenario

TWO_AGENTS = """
[world]
dt = 0.02
seed = 3

[arena]
width = 800
height = 400

[[objects]]
name = "destination"
kind = "marker"
position = [400, 200]

[[obstacles]]
name = "rock"
shape = "box"
position = [400, 330]
size = [40, 40]

[[agents]]
name = "commAgent"
position = [60, 200]
sensor_radius = 60
comm_radius = 300
colour = "#3ca0ff"

[[agents]]
name = "recAgent"
position = [740, 200]
sensor_radius = 80
comm_radius = 300
sensor_shape = true
colour = "#50dc64"

[goal]
agents = ["commAgent", "recAgent"]
at = "destination"
"""


@pytest.fixture
def two_agents_text() -> str:
    """The TOML text of :func:`two_agents`."""
    return TWO_AGENTS


@pytest.fixture
def two_agents() -> Scenario:
    """Two agents on opposite sides of an 800 x 400 arena, a marker in the middle."""
    return parse_scenario(TWO_AGENTS)
