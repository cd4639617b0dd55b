"""Read TTAEMS text into s-expressions: nested lists of strings.

The lexer knows three tokens: ``(``, ``)`` and atoms (a run of characters other
than whitespace, parentheses, ``;`` and ``"``, or a double-quoted string on one
line). ``;`` starts a comment that runs to the end of the line.

Two readers build the same tree. :func:`read_fast` hands the token stream to the
C JSON parser and yields plain ``list`` and ``str`` (a 10,000-method file has
half a million tokens; a Python loop over them alone would eat the parse budget).
:func:`read_located` builds :class:`SList` and :class:`Atom`, subclasses that
also remember their offset, and is used to point at the error when the fast read
(or what is built from it) fails. :func:`offset_of` gives a node's offset, or -1
for a node of the fast tree.
"""

from __future__ import annotations

import json
import re
from bisect import bisect_right
from typing import cast, final

from taems._exceptions import Location, ParseError

__all__ = [
    "Atom",
    "Node",
    "SList",
    "Text",
    "flat_field",
    "offset_of",
    "read_fast",
    "read_located",
]

# Whitespace matches nothing, so finditer skips it; a lone '"' is an unterminated string.
_TOKEN = re.compile(r'[()]|;[^\n]*|"[^"\n]*"|[^\s();"]+|"')
_COMMENT = re.compile(r";[^\n]*")
_INNERMOST = re.compile(r"\(([^()]*)\)")
_FAST_TOKEN = re.compile(r"[()]|\{[^{}]*\}|[^\s(){}]+")


@final
class Atom(str):
    """A word or number with its offset; ``quoted`` when it was written as a string."""

    offset: int
    quoted: bool


@final
class SList(list["Node"]):
    """A parenthesised list with the offset of its ``(``."""

    __slots__ = ("offset",)

    offset: int


Node = str | list["Node"]
"""An atom (``str``) or a list of nodes."""


def offset_of(node: Node) -> int:
    """Where ``node`` was written, or -1 when it comes from :func:`read_fast`."""
    kind = type(node)
    if kind is Atom or kind is SList:
        offset: int = getattr(node, "offset")  # noqa: B009 - faster than isinstance on a union
        return offset
    return -1


def is_quoted(node: Node) -> bool:
    """Whether an atom was written as a double-quoted string."""
    return isinstance(node, Atom) and node.quoted


@final
class Text:
    """A source text and its name, for turning offsets into line and column."""

    __slots__ = ("text", "file", "_line_starts")

    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.file = file
        self._line_starts: list[int] | None = None

    def locate(self, offset: int) -> Location:
        """The 1-based line and column of ``offset``."""
        if self._line_starts is None:
            self._line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        line = bisect_right(self._line_starts, offset)
        return Location(self.file, line, offset - self._line_starts[line - 1] + 1)


def read_fast(text: str) -> list[list[Node]] | None:
    """The top-level lists of ``text``, or ``None`` if it needs :func:`read_located`.

    Innermost lists (fields such as ``(density 1)``, most of a file) come back as
    one string ``"{density 1}"`` rather than a list: strings are not tracked by
    the garbage collector, and a 10,000-method file has 150,000 such lists. Use
    :func:`flat_field` to split one. ``None`` means the text is malformed or has
    something this trick cannot carry (quoted strings, backslashes, braces): the
    located reader then reports or reads it.
    """
    if '"' in text or "\\" in text or "{" in text or "}" in text:
        return None
    body = _COMMENT.sub("", text) if ";" in text else text
    body = _INNERMOST.sub(r"{\1}", " ".join(body.split()))
    tokens = _FAST_TOKEN.findall(body)
    if not tokens:
        return []
    joined = '["' + '","'.join(tokens) + '"]'
    joined = joined.replace('"(",', "[").replace(',")"', "]").replace('")"', "]")
    joined = joined.replace('"("', "[")
    try:
        tree = json.loads(joined)
    except (json.JSONDecodeError, RecursionError):  # deep nesting: the located reader copes
        return None
    if not isinstance(tree, list) or not all(isinstance(spec, list) for spec in tree):
        return None
    return tree


def flat_field(node: Node) -> list[Node] | None:
    """The items of a field :func:`read_fast` kept as ``"{name value ...}"``, else ``None``."""
    if type(node) is str and node[:1] == "{":
        return cast("list[Node]", node[1:-1].split())
    return None


def read_located(source: Text) -> list[SList]:
    """The top-level lists of the text, each node knowing its offset.

    Raises:
        ParseError: an unbalanced parenthesis, an unterminated string, or an
            atom outside any list.
    """
    stack: list[SList] = []
    top: list[SList] = []
    current: SList | None = None
    for match in _TOKEN.finditer(source.text):
        token = match.group()
        first = token[0]
        if first == "(":
            node = SList()
            node.offset = match.start()
            if current is not None:
                current.append(node)
                stack.append(current)
            current = node
        elif first == ")":
            if current is None:
                raise ParseError(source.locate(match.start()), "", "'(' or end of file", "')'")
            if stack:
                current = stack.pop()
            else:
                top.append(current)
                current = None
        elif first == ";":
            continue
        elif first == '"' and (len(token) == 1 or token[-1] != '"'):
            raise ParseError(
                source.locate(match.start()), "", "a closing '\"' on the same line", "end of line"
            )
        elif current is None:
            raise ParseError(source.locate(match.start()), "", "'(' starting a spec", repr(token))
        else:
            quoted = first == '"'
            atom = Atom(token[1:-1] if quoted else token)
            atom.offset = match.start()
            atom.quoted = quoted
            current.append(atom)
    if current is not None:
        opening = (stack[0] if stack else current).offset
        raise ParseError(
            source.locate(len(source.text)),
            "",
            f"')' closing the '(' at {source.locate(opening)}",
            "end of file",
        )
    return top
