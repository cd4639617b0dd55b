"""Session settings validate their fields and produce the zenoh config they describe."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agentrt.transport.zenoh_config import ZenohSettings


def test_settings_become_the_zenoh_config_keys() -> None:
    settings = ZenohSettings(
        mode="client",
        listen=("tcp/127.0.0.1:0",),
        connect=("tcp/127.0.0.1:7447",),
        user="alice",
        password="secret",
    )
    conf = settings.to_config()
    assert json.loads(conf.get_json("mode")) == "client"
    assert json.loads(conf.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7447"]
    assert json.loads(conf.get_json("listen/endpoints")) == ["tcp/127.0.0.1:0"]
    assert json.loads(conf.get_json("scouting/multicast/enabled")) is False
    assert json.loads(conf.get_json("transport/auth/usrpwd/user")) == "alice"
    assert "secret" not in repr(settings)
    assert "secret" not in " ".join(settings.to_args())


def test_a_config_file_is_loaded_first_and_the_fields_override_it(tmp_path: Path) -> None:
    path = tmp_path / "router.json5"
    path.write_text(
        '{ mode: "peer", access_control: { enabled: true, default_permission: "deny" } }'
    )
    conf = ZenohSettings(mode="router", config_file=path).to_config()
    assert json.loads(conf.get_json("mode")) == "router"
    assert json.loads(conf.get_json("access_control/enabled")) is True


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mode": "broker"}, "expected one of peer, client, router"),
        ({"user": "a"}, "both user and password"),
        ({"connect": ("127.0.0.1:7447",)}, "expected PROTOCOL/ADDRESS"),
        ({"mode": "client"}, "needs at least one connect endpoint"),
    ],
)
def test_bad_settings_say_what_was_expected(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ZenohSettings(**kwargs)  # type: ignore[arg-type]
