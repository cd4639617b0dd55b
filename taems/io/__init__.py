"""Reading and writing task structures: TTAEMS text, and TOML/JSON via pydantic."""

from taems.io.structured import dumps_json, dumps_toml, load_any, loads_json, loads_toml
from taems.io.ttaems import Parsed, SourceMap, dumps, load, loads, parse

__all__ = [
    "Parsed",
    "SourceMap",
    "dumps",
    "dumps_json",
    "dumps_toml",
    "load",
    "load_any",
    "loads",
    "loads_json",
    "loads_toml",
    "parse",
]
