"""The paper's exchange as agent behaviours, over the in-memory transport on a virtual clock."""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator
from pathlib import Path

import pytest

import taems
from agentrt import AID, ACLMessage, Agent, Container, Performative, VirtualClock
from agentrt.protocols import Accept, ContractNetInitiator, Round
from scheduler import Criteria, Verdict
from scheduler.behaviours import (
    ONTOLOGY,
    ContentError,
    HelpRequester,
    HelpResponder,
    Planner,
    decode_request,
    encode_request,
    inline,
)
from scheduler.collaboration import CoordinationRequest

POLICE_TEXT = (Path(__file__).parents[2] / "scenarios" / "police.ttaems").read_text()
PAPER = Criteria(quality=0.5, duration=0.4, cost=0.1)
HELP = "Help-Remove-Blockage-Team"


@pytest.fixture
async def container() -> AsyncIterator[Container]:
    asyncio.get_running_loop().set_debug(True)
    async with Container(platform="test", clock=VirtualClock(autojump=True)) as c:
        yield c


def police() -> taems.Structure:
    return taems.loads(POLICE_TEXT, file="police.ttaems")


async def pair(
    container: Container, helper_criteria: Criteria, helper: taems.Structure | None = None
) -> tuple[HelpRequester, HelpResponder]:
    a = Planner(police(), PAPER, agent="Police-A", run_in=inline)
    b = Planner(helper or police(), helper_criteria, agent="Police-B", run_in=inline)
    await a.replan()
    await b.replan()
    responder = HelpResponder(b)
    responder.start(await container.start(Agent("Police-B")))
    requester = HelpRequester(a, timeout=5.0)
    (await container.start(Agent("Police-A"))).add_behaviour(requester)
    await requester.wait_ended()
    return requester, responder


async def test_police_b_grants_and_both_plans_reflect_the_commitment(
    container: Container,
) -> None:
    requester, responder = await pair(container, Criteria(quality=0.5))
    (exchange,) = requester.exchanges
    assert exchange.verdict is Verdict.ACCEPT
    assert exchange.request == CoordinationRequest("Police-A", "Police-B", HELP, 6.0, 2.0, 1.0)
    assert exchange.agreed == exchange.request
    a, b = requester.planner, responder.planner
    assert [c.task for c in a.commitments] == [c.task for c in b.commitments] == [HELP]
    assert a.commitments[0].deadline == b.commitments[0].deadline == 6.0
    assert a.plan is not None and b.plan is not None
    assert a.plan.elements[-1] == ("Remove-Blockage-Team", 1.0, 6.0)
    assert (a.plan.finish_time, a.plan.quality, a.plan.cost) == (6.0, 11.0, 6.0)
    assert b.plan.elements[0] == (HELP, 1.0, 6.0)


async def test_a_counter_proposal_is_reconsidered_and_taken(container: Container) -> None:
    requester, responder = await pair(container, Criteria(quality=1.0))
    (exchange,) = requester.exchanges
    assert exchange.verdict is Verdict.COUNTER
    assert exchange.agreed is not None
    assert (exchange.agreed.earliest_start_time, exchange.agreed.deadline) == (4.0, 9.0)
    a, b = requester.planner, responder.planner
    assert a.plan is not None and b.plan is not None
    assert a.plan.elements[-1] == ("Remove-Blockage-Team", 4.0, 9.0)
    assert b.plan.methods == ("Patrol-South", HELP, "Patrol-North")
    assert b.commitments[0].earliest_start_time == 4.0


async def test_a_helper_without_the_method_refuses_and_nobody_commits(
    container: Container,
) -> None:
    # Police-B's own structure knows nothing of the joint action: cut its placeholder.
    before, rest = POLICE_TEXT.split("; Police-A's view of Police-B's part")
    _, patrols = rest.split("(spec_task_group\n   (label Patrol-District)")
    text = before + "(spec_task_group\n   (label Patrol-District)" + patrols
    patrols_only = taems.loads(text, file="patrols.ttaems")
    assert HELP not in patrols_only.index.methods
    requester, responder = await pair(container, Criteria(quality=0.5), patrols_only)
    (exchange,) = requester.exchanges
    assert exchange.verdict is Verdict.REJECT
    assert exchange.agreed is None
    assert requester.planner.commitments == responder.planner.commitments == ()
    assert requester.planner.plan is not None
    assert requester.planner.plan.methods[-1] == "Remove-Blockage-Self"


async def test_malformed_content_is_not_understood_and_the_helper_keeps_going(
    container: Container,
) -> None:
    b = Planner(police(), Criteria(quality=0.5), agent="Police-B", run_in=inline)
    HelpResponder(b).start(await container.start(Agent("Police-B")))
    asker = await container.start(Agent("Asker"))

    async def take_nothing(round: Round) -> Accept:
        return Accept([])

    answers = []
    for content in (
        '{"task": 3}',
        encode_request(CoordinationRequest("Asker", "Police-B", HELP, 6.0, 2.0, 1.0)),
    ):
        cfp = ACLMessage(
            Performative.CFP, receivers=(AID("Police-B"),), content=content, ontology=ONTOLOGY
        )
        initiator = ContractNetInitiator(cfp, timeout=5.0, decide=take_nothing)
        answers.append((await initiator.start(asker).result()).rounds[0])
    assert answers[0].not_understood and "'from_agent' is missing" in str(
        answers[0].not_understood[0].content
    )
    (proposal,) = answers[1].proposals
    assert json.loads(str(proposal.content))["verdict"] == "accept"


def test_the_content_round_trips_and_names_bad_fields() -> None:
    request = CoordinationRequest("Police-A", "Police-B", HELP, 6.0, 2.0, 1.0)
    assert decode_request(encode_request(request, verdict="accept")) == request
    with pytest.raises(ContentError, match="'deadline': expected a number"):
        decode_request(encode_request(request).replace("6.0", '"soon"'))
    with pytest.raises(ContentError, match="not JSON"):
        decode_request("{")
    with pytest.raises(ContentError, match="no content"):
        decode_request(None)
