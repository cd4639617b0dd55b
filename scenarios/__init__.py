"""Scenarios shipped with agentrt: the paper's two-agent demo and Robot Rescue."""

__all__: list[str] = []
