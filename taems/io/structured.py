"""Task structures as TOML or JSON: pydantic's own serialisation of the model.

For users who would rather not write s-expressions. The document is
``Structure.model_dump(mode="json", exclude_defaults=True)``: top-level arrays
``agents``, ``nodes`` (each with ``kind`` = ``"task"`` or ``"method"``),
``interrelationships``, ``resources``, ``commitments``, ``schedules``, ``criteria``
and ``attributes``; a distribution is an array of ``[value, probability]`` pairs.
Unknown fields are errors (the model forbids extras), reported with the file, the
line of the offending entry and the field path.

Python reads TOML (``tomllib``) but cannot write it, so :func:`dumps_toml` has a
small emitter for exactly the shapes the model produces.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TypeAlias

from pydantic import ValidationError

from taems._exceptions import Location, ParseError, StructureError
from taems.io import ttaems
from taems.model import Structure
from taems.validation import validate

__all__ = ["dumps_json", "dumps_toml", "load_any", "loads_json", "loads_toml"]

_Json: TypeAlias = "None | bool | int | float | str | list[_Json] | dict[str, _Json]"


def _document(structure: Structure) -> dict[str, _Json]:
    """The model dump without defaults, but with every node's ``kind`` (the discriminator)."""
    data: dict[str, _Json] = structure.model_dump(mode="json", exclude_defaults=True)
    nodes = data.get("nodes")
    if isinstance(nodes, list):
        data["nodes"] = [
            {"kind": model.kind, **node} if isinstance(node, dict) else node
            for node, model in zip(nodes, structure.nodes, strict=True)
        ]
    return data


def dumps_json(structure: Structure) -> str:
    """The structure as indented JSON (defaults left out)."""
    return json.dumps(_document(structure), indent=2, ensure_ascii=False) + "\n"


def loads_json(text: str, *, file: str = "<string>") -> Structure:
    """Read and validate a JSON structure.

    Raises:
        ParseError: malformed JSON or a field the model does not accept.
        StructureError: the structure is inconsistent.
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        raise ParseError(
            Location(file, error.lineno, error.colno), "json", "valid JSON", error.msg
        ) from None
    except RecursionError:
        raise ParseError(
            Location(file, 1, 1),
            "json",
            "nesting a structure can have",
            "arrays or objects nested too deeply",
        ) from None
    return _build(data, text, file, "json")


def dumps_toml(structure: Structure) -> str:
    """The structure as TOML (defaults left out)."""
    data = _document(structure)
    out: list[str] = []
    for key, value in data.items():
        if isinstance(value, list) and all(isinstance(v, dict) for v in value):
            for table in value:
                assert isinstance(table, dict)
                _table(out, key, table)
        else:
            out.append(f"{key} = {_value(value)}")
    return "\n".join(out).lstrip("\n") + "\n"


def loads_toml(text: str, *, file: str = "<string>") -> Structure:
    """Read and validate a TOML structure.

    Raises:
        ParseError: malformed TOML or a field the model does not accept.
        StructureError: the structure is inconsistent.
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        match = re.search(r"\(at line (\d+), column (\d+)\)", str(error))
        line, column = (int(match[1]), int(match[2])) if match else (1, 1)
        message = re.sub(r"\s*\(at line \d+, column \d+\)", "", str(error))
        raise ParseError(Location(file, line, column), "toml", "valid TOML", message) from None
    except RecursionError:
        raise ParseError(
            Location(file, 1, 1),
            "toml",
            "nesting a structure can have",
            "arrays or tables nested too deeply",
        ) from None
    return _build(data, text, file, "toml")


def load_any(path: str | Path) -> Structure:
    """Read a structure by file suffix: ``.toml``, ``.json``, else TTAEMS text.

    Raises:
        OSError: the file cannot be read.
        ParseError: the text is malformed.
        StructureError: the structure is inconsistent.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return loads_toml(text, file=str(path))
    if suffix == ".json":
        return loads_json(text, file=str(path))
    return ttaems.loads(text, file=str(path))


def _build(data: object, text: str, file: str, kind: str) -> Structure:
    try:
        structure = Structure.model_validate(data)
    except ValidationError as error:
        first = error.errors()[0]
        path = ".".join(str(p) for p in first["loc"])
        location = _locate(data, first["loc"], text, file)
        expected = first["msg"].lower()
        raise ParseError(location, f"{kind} field {path}", expected, _found(first)) from None
    issues = validate(structure)
    if issues:
        # Locate each issue by its label's first appearance in the text.
        located = tuple(
            type(issue)(issue.label, issue.message, _find(text, issue.label, file))
            for issue in issues
        )
        raise StructureError(located)
    return structure


def _found(error: Mapping[str, object]) -> str:
    value = error.get("input")
    shown = repr(value)
    return shown if len(shown) <= 60 else shown[:57] + "..."


def _locate(data: object, loc: Sequence[int | str], text: str, file: str) -> Location:
    """The line of the field at fault: found after the label of the entry it belongs to.

    Validation errors carry a path, not a position, so the entry is found by its
    label in the text and the field by its key after that.
    """
    label: str | None = None
    node = data
    for step in loc:
        if isinstance(node, dict) and isinstance(step, str) and step in node:
            node = node[step]
        elif isinstance(node, list) and isinstance(step, int) and 0 <= step < len(node):
            node = node[step]
        else:
            continue
        if isinstance(node, dict) and isinstance(node.get("label"), str):
            label = node["label"]
    begin = 0
    if label is not None:
        found = _find(text, label, file)
        if found is not None:
            begin = _offset(text, found)
    key = next((step for step in reversed(loc) if isinstance(step, str)), None)
    if key is not None:
        match = re.compile(rf'(^|\n)\s*"?{re.escape(key)}"?\s*[=:]').search(text, begin)
        if match is not None:
            begin = match.start() + len(match.group(1))
            begin += len(text[begin:]) - len(text[begin:].lstrip())
    line = text.count("\n", 0, begin) + 1
    column = begin - (text.rfind("\n", 0, begin) + 1) + 1
    return Location(file, line, column)


def _find(text: str, label: str, file: str) -> Location | None:
    """Where ``label = "X"`` (TOML) or ``"label": "X"`` (JSON) is written."""
    quoted = "|".join(re.escape(q) for q in (json.dumps(label), f"'{label}'"))
    match = re.search(rf'"?label"?\s*[=:]\s*(?:{quoted})', text)
    if match is None:
        return None
    index = match.start()
    line = text.count("\n", 0, index) + 1
    column = index - (text.rfind("\n", 0, index) + 1) + 1
    return Location(file, line, column)


def _offset(text: str, location: Location) -> int:
    """The text offset of a 1-based line and column."""
    start = 0
    for _ in range(location.line - 1):
        start = text.index("\n", start) + 1
    return start + location.column - 1


def _table(out: list[str], name: str, table: Mapping[str, _Json]) -> None:
    out.append("")
    out.append(f"[[{name}]]")
    nested: list[tuple[str, list[_Json]]] = []
    for key, value in table.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            nested.append((key, value))
        else:
            out.append(f"{key} = {_value(value)}")
    for key, tables in nested:
        for sub in tables:
            assert isinstance(sub, dict)
            _table(out, f"{name}.{key}", sub)


def _value(value: _Json) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_value(v)}" for k, v in value.items()) + "}"
    raise ValueError(f"{value!r} cannot be written as TOML")
