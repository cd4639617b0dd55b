"""Read TTAEMS text into located s-expressions.

The lexer knows three tokens: ``(``, ``)`` and atoms (a run of characters other
than whitespace, parentheses, ``;`` and ``"``, or a double-quoted string). ``;``
starts a comment that runs to the end of the line. Every node keeps the
:class:`~taems.Location` of its first character so later errors can point at it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import final

from taems._exceptions import Location, ParseError

__all__ = ["Atom", "SList", "read"]

_DELIMITERS = frozenset('();"')


@final
@dataclass(frozen=True, slots=True)
class Atom:
    """A word or number; ``quoted`` when it was written as a string."""

    text: str
    location: Location
    quoted: bool = False


@final
@dataclass(frozen=True, slots=True)
class SList:
    """A parenthesised list of atoms and lists."""

    items: tuple[Atom | SList, ...]
    location: Location


def read(text: str, file: str) -> tuple[SList, ...]:
    """Split ``text`` into its top-level lists.

    Raises:
        ParseError: an unbalanced parenthesis, an unterminated string, or an
            atom outside any list.
    """
    stack: list[tuple[Location, list[Atom | SList]]] = []
    top: list[SList] = []
    line, column = 1, 1
    i, n = 0, len(text)
    while i < n:
        char = text[i]
        here = Location(file, line, column)
        if char == "\n":
            line, column = line + 1, 1
            i += 1
            continue
        if char.isspace():
            i += 1
            column += 1
            continue
        if char == ";":
            end = text.find("\n", i)
            end = n if end < 0 else end
            column += end - i
            i = end
            continue
        if char == "(":
            stack.append((here, []))
            i += 1
            column += 1
            continue
        if char == ")":
            if not stack:
                raise ParseError(here, "", "'(' or end of file", "')'")
            start, items = stack.pop()
            node = SList(tuple(items), start)
            if stack:
                stack[-1][1].append(node)
            else:
                top.append(node)
            i += 1
            column += 1
            continue
        if char == '"':
            end = text.find('"', i + 1)
            if end < 0 or "\n" in text[i:end]:
                raise ParseError(here, "", "a closing '\"' on the same line", "end of line")
            atom = Atom(text[i + 1 : end], here, quoted=True)
            column += end + 1 - i
            i = end + 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in _DELIMITERS:
                j += 1
            atom = Atom(text[i:j], here)
            column += j - i
            i = j
        if not stack:
            raise ParseError(here, "", "'(' starting a spec", repr(atom.text))
        stack[-1][1].append(atom)
    if stack:
        start, _ = stack[-1]
        raise ParseError(
            Location(file, line, column), "", f"')' closing the '(' at {start}", "end of file"
        )
    return tuple(top)
