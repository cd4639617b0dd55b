"""Scenario files: valid ones load, malformed ones name file, key and reason."""

from __future__ import annotations

from pathlib import Path

import pytest

from world import ScenarioError, load_scenario, parse_scenario


def test_valid_scenario_loads_with_defaults(tmp_path: Path, two_agents_text: str) -> None:
    file = tmp_path / "s.toml"
    file.write_text(two_agents_text)
    scenario = load_scenario(file)
    assert [a.name for a in scenario.agents] == ["commAgent", "recAgent"]
    assert scenario.agent("recAgent").sensor_shape is True
    assert scenario.agent("commAgent").mass == 1.0
    assert scenario.comms.loss == 0.0


def test_bad_value_names_file_and_key(tmp_path: Path, two_agents_text: str) -> None:
    file = tmp_path / "bad.toml"
    file.write_text(two_agents_text.replace("sensor_radius = 80", "sensor_radius = -5"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(file)
    assert info.value.path == str(file)
    assert info.value.key == "agents[1].sensor_radius"
    assert "greater than or equal to 0" in info.value.reason


def test_unknown_key_is_rejected() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario("[arena]\nwidht = 3\n", path="typo.toml")
    assert info.value.key == "arena.widht"
    assert str(info.value).startswith("typo.toml: arena.widht:")


def test_toml_syntax_error_gives_line() -> None:
    with pytest.raises(ScenarioError) as info:
        parse_scenario("[world]\ndt = = 1\n", path="syntax.toml")
    assert info.value.key == "<toml>"
    assert "line 2" in info.value.reason


def test_goal_must_name_known_agents_and_objects(two_agents_text: str) -> None:
    text = two_agents_text.replace('at = "destination"', 'at = "nowhere"')
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert info.value.key == "goal.at"
    assert "nowhere" in info.value.reason


def test_duplicate_agent_names_are_rejected(two_agents_text: str) -> None:
    text = two_agents_text.replace('name = "recAgent"', 'name = "commAgent"')
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert info.value.key == "agents[1].name"


def test_missing_file_is_a_scenario_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path / "absent.toml")
    assert info.value.key == "<file>"
