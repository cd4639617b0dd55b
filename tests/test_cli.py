"""The command line assembles and answers without side effects."""

import subprocess
import sys

from agentrt.cli import main


def test_version_flag_prints_the_distribution_version() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "agentrt.cli", "--version"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert out.stdout.startswith("agentrt ")


def test_no_command_prints_help_and_returns_2() -> None:
    assert main([]) == 2
