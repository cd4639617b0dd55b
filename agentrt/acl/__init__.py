"""FIPA-ACL: performatives, agent identifiers, messages, codecs and templates."""

__all__: list[str] = []
