"""agentrt: a JADE-like agent platform on asyncio, with FIPA-ACL over Eclipse Zenoh."""

__all__: list[str] = []
