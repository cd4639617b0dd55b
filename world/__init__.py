"""The world process: pymunk physics behind each agent's perspective layer."""

__all__: list[str] = []
