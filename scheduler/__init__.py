"""Design-to-Criteria scheduling and the collaboration toolkit over TAEMS."""

__all__: list[str] = []
