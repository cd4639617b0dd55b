"""The negotiation demo runs as a program, ends by itself and picks the best offer."""

from __future__ import annotations

import subprocess
import sys

from scenarios.negotiation import NegotiationConfig, run


def test_the_demo_runs_as_a_program_and_prints_the_exchange() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "scenarios.negotiation", "--item", "Dune"],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    lines = out.stdout.splitlines()
    assert lines[1] == "buyer -> seller-a, seller-b, seller-c: cfp Dune"
    assert sorted(lines[2:5]) == [
        "seller-a -> buyer: propose 42",
        "seller-b -> buyer: propose 35",
        "seller-c -> buyer: propose 38",
    ]
    assert "buyer -> seller-b: accept-proposal Dune at 35" in lines
    assert "buyer -> seller-a: reject-proposal Dune at 42" in lines
    assert "buyer -> seller-c: reject-proposal Dune at 38" in lines
    assert lines[-1] == "buyer bought 'Dune' from seller-b for 35"


async def test_refusals_are_skipped_and_the_cheapest_proposal_wins() -> None:
    outcome = await run(NegotiationConfig(sellers={"s1": None, "s2": 20, "s3": 19, "s4": None}))
    assert (outcome.winner, outcome.price) == ("s3", 19)
    assert "s1 -> buyer: refuse out of stock" in outcome.transcript
    assert not any("reject-proposal" in line and "s1" in line for line in outcome.transcript)


async def test_nobody_proposing_ends_without_a_deal() -> None:
    outcome = await run(NegotiationConfig(sellers={"s1": None, "s2": None}))
    assert (outcome.winner, outcome.price) == (None, None)
    assert outcome.transcript[-1] == "buyer: nobody proposed"
