"""The public surfaces of agentrt.boot and of the zenoh transport modules are pinned."""

from __future__ import annotations

import subprocess
import sys

import agentrt.boot
import agentrt.transport.zenoh_bridge
import agentrt.transport.zenoh_config
import agentrt.transport.zenoh_directory
import agentrt.transport.zenoh_keys
import agentrt.transport.zenoh_link
import agentrt.transport.zenoh_transport


def test_boot_exports() -> None:
    assert sorted(agentrt.boot.__all__) == [
        "AgentLaunch", "AgentLoadError", "AgentSpec", "BootConfig", "BootConfigError",
        "LaunchedProcess", "Launcher", "PlatformSpec", "ProcessSpec", "RadioPlan",
        "RestartPolicy", "RouterError", "Supervisor", "Topology", "WorldSpec", "boot",
        "load_agent_class", "load_boot_config",
        "radio_plan", "run_agents", "stop_requested",
    ]  # fmt: skip
    for name in agentrt.boot.__all__:
        if name != "Topology":  # a Literal alias has no __name__
            assert getattr(agentrt.boot, name).__name__ == name


def test_zenoh_module_exports() -> None:
    modules = {
        agentrt.transport.zenoh_transport: ["TransportState", "ZenohTransport",
                                            "ZenohTransportStats"],
        agentrt.transport.zenoh_config: ["Mode", "ZenohSettings", "open_session"],
        agentrt.transport.zenoh_keys: ["InvalidNameError", "PlatformKeys", "validate_name"],
        agentrt.transport.zenoh_bridge: [
            "FEED_BATCH", "BridgeClosedError", "BridgeStatistics", "Channel", "LoopBridge",
        ],
        agentrt.transport.zenoh_directory: [
            "DirectoryDecodeError", "ZenohWhitePages", "ZenohYellowPages", "decode_entry",
            "decode_services", "encode_entry", "encode_services",
        ],
        agentrt.transport.zenoh_link: [
            "AgentAlreadyLiveError", "HostedAgent", "LinkClosedError",
            "LinkState", "Presence", "PresenceStream", "RawSample", "SampleStream", "ZenohLink",
        ],
    }  # fmt: skip
    for module, names in modules.items():
        assert sorted(module.__all__) == sorted(names), module.__name__
        for name in names:
            assert hasattr(module, name)


def test_an_agent_process_does_not_import_pydantic() -> None:
    code = "import sys, agentrt.boot.process; print('pydantic' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
