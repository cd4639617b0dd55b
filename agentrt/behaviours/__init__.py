"""Behaviours: the units of work an agent schedules on its event loop."""

__all__: list[str] = []
