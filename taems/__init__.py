"""TAEMS: task structures, their textual format and their semantics."""

__all__: list[str] = []
