# mypy: disallow-untyped-calls=False
"""``agentrt boot``: one platform from a boot file, each agent group in its own process.

Without a ``[world]`` table, the boot process opens the platform's listening
endpoint (``[platform] listen``), starts one process per agent group, waits until
every agent is live in the AMS and says so, and supervises them
(:mod:`agentrt.boot.supervisor`) until SIGINT, SIGTERM or ``--duration``
(counted from the moment all agents are live).

Topology (``[platform] topology``, see :data:`~agentrt.boot.config.Topology`):
by default boot's process is the zenoh router of the run and the agent processes
are its clients, so a boot of N processes sets up N links rather than a full peer
mesh; messages between agents take one hop through boot's router (zenoh's
own routing, in its threads, not Python). With ``"mesh"`` the children are peers
that find each other through boot (gossip) and link directly.

With a ``[world]`` table the run keeps the world's radio gate
(:mod:`agentrt.boot.radio`): a router started for the run enforces per-process
credentials and access rules, the world and every agent are its clients, and
boot's supervisor joins as user ``admin``; the world starts first, and its exit
ends the run with its exit code.
"""

from __future__ import annotations

import asyncio
import json
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

from agentrt.boot.config import BootConfig, BootConfigError, load_boot_config
from agentrt.boot.launcher import Launcher
from agentrt.boot.specs import agents_json, free_port, reachable, restart_policy, same_host
from agentrt.boot.stopping import stop_requested
from agentrt.boot.supervisor import ProcessSpec, Supervisor
from agentrt.boot.tools import Write
from agentrt.transport.zenoh_config import ZenohSettings
from agentrt.transport.zenoh_link import ZenohLink

__all__ = ["boot", "process_specs"]


async def boot(path: Path, *, duration: float | None, write: Write) -> int:
    """Run the boot file at ``path``; return the exit code of ``agentrt boot``.

    ``duration`` counts from the moment every agent is live in the AMS.

    Exit codes: 0 after SIGINT/SIGTERM/``--duration`` or when every agent ended
    well; the world's exit code when a world runs and exits; 1 when an agent
    process failed for good or the run's router could not start; 2 for an
    invalid boot file.
    """
    try:
        config = load_boot_config(path)
    except BootConfigError as error:
        write(f"agentrt boot: {error}")
        return 2
    stop = stop_requested()
    listen = config.platform.listen or (f"tcp/127.0.0.1:{free_port()}",)
    if config.world is not None:
        return await _radio_boot(config, listen, stop, duration, write)
    settings = replace(config.platform.settings(), listen=listen)
    with tempfile.TemporaryDirectory(prefix="agentrt-boot-") as folder:
        if settings.mode == "router" and not settings.multicast_scouting:
            settings = replace(settings, config_file=_no_scouting_delay(Path(folder)))
        launcher, link = await _open(config, settings)
    try:
        supervisor = Supervisor(link, say=write, launcher=launcher)
        return await supervisor.run(process_specs(config, listen), stop, duration=duration)
    finally:
        if launcher is not None:
            await launcher.aclose()
        link.close()


async def _open(config: BootConfig, settings: ZenohSettings) -> tuple[Launcher | None, ZenohLink]:
    """Start the launcher (if configured) while boot's own zenoh endpoint opens.

    The launcher's imports and the router's open overlap; if either fails, the
    other is closed before the error propagates.
    """
    if not config.platform.launcher:
        return None, await ZenohLink.open(settings, config.platform.name)
    launcher, link = await asyncio.gather(
        Launcher.start(), ZenohLink.open(settings, config.platform.name), return_exceptions=True
    )
    if isinstance(launcher, BaseException) or isinstance(link, BaseException):
        if isinstance(launcher, Launcher):
            await launcher.aclose()
        if isinstance(link, ZenohLink):
            link.close()
        raise launcher if isinstance(launcher, BaseException) else link  # type: ignore[misc]
    return launcher, link


def _no_scouting_delay(folder: Path) -> Path:
    """A zenoh config file that lets a router open at once.

    A zenoh 1.10 router (or peer) waits ``scouting/delay`` (500 ms) at open for
    scouted peers; with multicast scouting off there are none to wait for.
    """
    path = folder / "router.json5"
    path.write_text(json.dumps({"scouting": {"delay": 0}}), encoding="utf-8")
    return path


async def _radio_boot(
    config: BootConfig,
    listen: tuple[str, ...],
    stop: asyncio.Event,
    duration: float | None,
    write: Write,
) -> int:
    from agentrt.boot.radio import RouterError, radio_plan, run_folder, running_router

    with run_folder() as folder:
        plan = radio_plan(config, listen, Path(folder))
        try:
            async with running_router(plan):
                link = await ZenohLink.open(plan.admin_settings(), config.platform.name)
                try:
                    supervisor = Supervisor(link, say=write)
                    return await supervisor.run(
                        plan.agents, stop, duration=duration, world=plan.world
                    )
                finally:
                    link.close()
        except RouterError as error:
            write(f"agentrt boot: {error}")
            return 1


def process_specs(config: BootConfig, listen: tuple[str, ...]) -> list[ProcessSpec]:
    """The agent processes of a boot file without a world.

    With ``topology = "router"`` they are zenoh clients of boot's router; with
    ``"mesh"`` peers that connect to boot and listen on its host with a port of
    their own (so remote peers can link to them directly).

    Args:
        config: the validated boot file.
        listen: the boot's own listen endpoints, which the children connect to.
    """
    zenoh_args: list[str] = ["--platform", config.platform.name]
    for endpoint in listen:
        zenoh_args += ["--connect", reachable(endpoint)]
    if config.platform.topology == "router":
        zenoh_args += ["--mode", "client"]
    else:
        for endpoint in listen:
            zenoh_args += ["--listen", same_host(endpoint)]
    specs = []
    for key, agents in config.process_groups().items():
        argv = [
            sys.executable,
            "-m",
            "agentrt.boot.process",
            "--exit-with-parent",
            "--path",
            str(config.folder),
            *zenoh_args,
        ]
        argv += ["--agents", agents_json(agents)]
        restart, limit = restart_policy(agents)
        specs.append(ProcessSpec(key, tuple(argv), tuple(a.name for a in agents), restart, limit))
    return specs
