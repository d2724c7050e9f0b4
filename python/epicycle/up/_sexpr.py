"""A minimal s-expression reader with source offsets, for editing PDDL text written by UP.

Only what the translation needs: lists, atoms and `;` comments. Every list remembers the
offsets of its parentheses so that text can be inserted before its closing `)` or a child
can be cut out without reprinting the rest of the file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_TOKEN = re.compile(r";[^\n]*|\(|\)|[^\s();]+")


@dataclass
class SList:
    """A parenthesised list: `start` is the offset of `(`, `end` the offset just past `)`."""

    start: int
    end: int = -1
    items: list[SList | SAtom] = field(default_factory=list)

    def head(self) -> str:
        """Returns the first element lower-cased when it is an atom, else ''."""
        if self.items and isinstance(self.items[0], SAtom):
            return self.items[0].text.lower()
        return ""

    def atom(self, index: int) -> str:
        """Returns element `index` lower-cased when it is an atom, else ''."""
        item = self.items[index] if index < len(self.items) else None
        return item.text.lower() if isinstance(item, SAtom) else ""


@dataclass
class SAtom:
    """A bare token and its offsets."""

    text: str
    start: int
    end: int


def parse(text: str) -> list[SList | SAtom]:
    """Returns the top-level elements of `text`; raises ValueError on unbalanced parentheses."""
    stack: list[SList] = []
    top: list[SList | SAtom] = []
    for match in _TOKEN.finditer(text):
        token = match.group(0)
        if token.startswith(";"):
            continue
        if token == "(":
            node = SList(match.start())
            (stack[-1].items if stack else top).append(node)
            stack.append(node)
        elif token == ")":
            if not stack:
                raise ValueError(f"unbalanced ')' at offset {match.start()}")
            stack.pop().end = match.end()
        else:
            atom = SAtom(token, match.start(), match.end())
            (stack[-1].items if stack else top).append(atom)
    if stack:
        raise ValueError("unbalanced '(' at end of text")
    return top


def tokens(text: str) -> list[str]:
    """Returns the lower-cased tokens of `text` (parentheses included), for comparing atoms."""
    return [t.lower() for t in _TOKEN.findall(text) if not t.startswith(";")]


def to_text(node: SList | SAtom, source: str) -> str:
    """Returns the source text of `node`."""
    return source[node.start : node.end]
