"""Reading and writing task structures: TTAEMS text, and TOML/JSON via pydantic."""

from taems.io.ttaems import Parsed, SourceMap, dumps, load, loads, parse

__all__ = ["Parsed", "SourceMap", "dumps", "load", "loads", "parse"]
