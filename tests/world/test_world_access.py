"""Per-run credentials and router rules for radio mode (the files, not the router)."""

from __future__ import annotations

import json
import stat
from pathlib import Path

import pytest

from world.access import WORLD_USER, generate_access


def test_each_agent_may_put_only_on_its_own_outbox_and_hear_its_own_inbox(tmp_path: Path) -> None:
    access = generate_access(tmp_path, "demo", ["a", "b"], listen="tcp/127.0.0.1:7999")
    config = json.loads(access.router_config.read_text())
    acl = config["access_control"]
    assert acl["enabled"] is True and acl["default_permission"] == "deny"
    rules = {r["id"]: r for r in acl["rules"]}
    assert rules["a-put"]["key_exprs"] == [
        "agentrt/demo/outbox/a", "agentrt/demo/ams/a", "agentrt/demo/df/a"
    ]  # fmt: skip
    assert "agentrt/demo/inbox/a" in rules["a-sub"]["key_exprs"]
    assert not any(
        "inbox/b" in k for k in rules["a-sub"]["key_exprs"] + rules["a-hear"]["key_exprs"]
    )
    assert not any("inbox" in k for k in rules["a-put"]["key_exprs"])
    policies = {tuple(p["subjects"]): p["rules"] for p in acl["policies"]}
    assert policies[("trusted",)] == ["full"]
    assert all(r.startswith("b-") for r in policies[("user-b",)])
    subjects = {s["id"]: s["usernames"] for s in acl["subjects"]}
    assert subjects["trusted"] == [WORLD_USER, "admin"] and subjects["user-a"] == ["a"]
    assert config["scouting"]["multicast"]["enabled"] is False


def test_credentials_are_fresh_private_and_complete(tmp_path: Path) -> None:
    first = generate_access(tmp_path / "1", "demo", ["a"], listen="tcp/127.0.0.1:7999")
    second = generate_access(tmp_path / "2", "demo", ["a"], listen="tcp/127.0.0.1:7999")
    assert set(first.passwords) == {WORLD_USER, "admin", "a"}
    assert first.passwords["a"] != second.passwords["a"]
    lines = (tmp_path / "1" / "credentials.txt").read_text().splitlines()
    assert sorted(lines) == sorted(f"{u}:{p}" for u, p in first.passwords.items())
    for name in ("credentials.txt", "router.json5"):
        assert stat.S_IMODE((tmp_path / "1" / name).stat().st_mode) == 0o600
    settings = first.client_settings("a")
    assert settings.mode == "client" and settings.user == "a"
    assert first.child_env("a")["AGENTRT_ZENOH_PASSWORD"] == first.passwords["a"]
    router = first.router_settings()
    assert router.mode == "router" and router.config_file == first.router_config


def test_reserved_and_invalid_names_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="reserved"):
        generate_access(tmp_path, "demo", ["world"], listen="tcp/127.0.0.1:7999")
    with pytest.raises(ValueError, match="not allowed"):
        generate_access(tmp_path, "demo", ["a/b"], listen="tcp/127.0.0.1:7999")
