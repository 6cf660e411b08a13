"""A token scan of an ``.asl`` text: each name where it stands, and what it is there.

The parser's nodes carry spans down to plans and body steps, not to the
names inside a term; an editor needs the place of each name (``!g`` at
line 3, column 9) and works on text that does not parse while it is typed.
This scan needs neither: it splits the text into tokens as the grammar's
lexer does (``grammar.lark``: comments, strings, numbers, atoms such as
``.print`` or ``a.b``, variables), cuts it into top-level clauses at a
``.`` outside brackets (or at the ``}`` that closes a directive), and gives
each name a role from the tokens before it: ``.name`` an internal action,
``!g`` / ``!!g`` a goal posted, ``?b`` a test goal, ``+b`` / ``-b`` a belief
added or removed, the same at the start of a clause a plan's trigger, a
clause's first name a belief or a rule's head.
"""

from __future__ import annotations

import re
from bisect import bisect_right
from dataclasses import dataclass

from ..core.ir import Span

__all__ = ["Occ", "Scan", "scan"]

_TOKEN = re.compile(
    r"""(?P<ws>\s+)|(?P<comment>//[^\n\r]*|/\*(?:.|\n|\r)*?\*/)|(?P<string>"(?:[^"\\\n\r]|\\.)*"?)"""
    r"""|(?P<number>[0-9]*\.[0-9]+(?:[eE][+-]?[0-9]+)?|[0-9]+[eE][+-]?[0-9]+|[0-9]+)"""
    r"""|(?P<atom>(?:[a-z]|\.[A-Za-z0-9_])(?:[A-Za-z0-9_]|\.[A-Za-z0-9_])*|'[^'\n]*'?)"""
    r"""|(?P<var>[A-Z_][A-Za-z0-9_]*)|(?P<punct>:-|<-|!!|-\+|\+\+|--|\+<|\+>|::|.)""",
    re.DOTALL,
)
_OPEN = {"(": ")", "[": "]", "{": "}"}
_KEYWORDS = {"not", "div", "mod", "true", "false", "if", "elif", "else", "while", "for"}
_BELIEF_OPS = {"+", "-", "-+", "++", "--", "+<", "+>"}


@dataclass(frozen=True, slots=True)
class Occ:
    """One name in the text.

    ``role``: ``internal`` (``.print``), ``goal`` (``!g``, ``!!g``), ``test``
    (``?b``), ``belief`` (``+b``, ``-b``, ``-+b`` in a body), ``trigger``
    (a plan's ``+b`` / ``+!g`` / ``+?g``: ``kind`` says which), ``fact`` (an
    initial belief), ``head`` (a rule's head), ``initial`` (an initial goal
    ``!g.``), ``literal`` (any other name: a condition, an argument),
    ``label`` (a plan's label), ``var`` (a variable) or ``include`` (the file an ``include`` names;
    ``name`` is the string's content).
    """

    name: str
    arity: int | None
    role: str
    span: Span
    clause: int
    """The index of the top-level clause it is in (:attr:`Scan.clauses`)."""
    kind: str = ""
    """For a ``trigger``: ``belief``, ``achieve`` or ``test``; its ``op`` is in ``op``."""
    op: str = ""


@dataclass
class Scan:
    """The names of one text and its top-level clauses (``(start, end)`` character offsets, end exclusive)."""

    occs: list[Occ]
    clauses: list[tuple[int, int]]

    def at(self, line: int, column: int) -> Occ | None:
        """The name covering 1-based ``line``:``column`` (the cursor just after a name counts)."""
        for o in self.occs:
            s = o.span
            if s.line == line and s.column <= column <= (s.end_column or s.column):
                return o
        return None

    def clause_of(self, offset: int) -> int | None:
        """The index of the clause holding the character ``offset``."""
        for i, (start, end) in enumerate(self.clauses):
            if start <= offset <= end:
                return i
        return None


class _Pos:
    """Offsets to 1-based lines and columns."""

    def __init__(self, text: str):
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def span(self, path: str, start: int, end: int) -> Span:
        line = bisect_right(self.starts, start)
        end_line = bisect_right(self.starts, end)
        return Span(path, line, start - self.starts[line - 1] + 1, end_line, end - self.starts[end_line - 1] + 1)


def _tokens(text: str) -> list[tuple[str, str, int, int]]:
    out = []
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind not in ("ws", "comment"):
            out.append((kind, m.group(), m.start(), m.end()))
    return out


def _arity(toks: list, i: int) -> int | None:
    """The number of arguments of the name at ``toks[i]`` (0 without parentheses; None when they do not close)."""
    if i + 1 >= len(toks) or toks[i + 1][1] != "(" or toks[i + 1][2] != toks[i][3]:
        return 0
    depth, commas = 0, 0
    for kind, text, _s, _e in toks[i + 1:]:
        if kind != "punct":
            continue
        if text in _OPEN:
            depth += 1
        elif text in (")", "]", "}"):
            depth -= 1
            if depth == 0:
                return commas + 1
        elif text == "," and depth == 1:
            commas += 1
        elif text == "." and depth == 0:
            break
    return None


def _clauses(toks: list, text_len: int) -> list[tuple[int, int, int, int]]:
    """``(first token, last token, start offset, end offset)`` of each top-level clause."""
    out = []
    depth = 0
    first = 0
    for i, (kind, text, _s, end) in enumerate(toks):
        if kind != "punct":
            continue
        if text in _OPEN:
            depth += 1
        elif text in (")", "]", "}"):
            depth = max(0, depth - 1)
            if text == "}" and depth == 0 and toks[first][1] == "{":  # a directive: `{ include("f.asl") }`
                out.append((first, i, toks[first][2], end))
                first = i + 1
        elif text == "." and depth == 0:
            out.append((first, i, toks[first][2] if first < len(toks) else end, end))
            first = i + 1
    if first < len(toks):  # the clause being typed
        out.append((first, len(toks) - 1, toks[first][2], text_len))
    return out


def scan(text: str, path: str) -> Scan:
    """The names in ``text`` (the file ``path``), each with its role, and its clauses."""
    toks = _tokens(text)
    pos = _Pos(text)
    occs: list[Occ] = []
    clauses = _clauses(toks, len(text))
    for ci, (first, last, _start, _end) in enumerate(clauses):
        head = first
        if toks[head][1] == "@" and head + 1 <= last:  # a label: `@name[annots]` or `@[annots]` before the trigger
            head += 1 if toks[head + 1][1] == "[" else 2
            if head <= last and toks[head][1] == "[":
                depth = 0
                while head <= last:
                    depth += {"[": 1, "]": -1}.get(toks[head][1], 0)
                    head += 1
                    if depth == 0:
                        break
        is_rule = any(t[1] == ":-" for t in toks[first:last + 1])
        for i in range(first, last + 1):
            kind, tok, start, end = toks[i]
            if kind == "var":
                occs.append(Occ(tok, None, "var", pos.span(path, start, end), ci))
                continue
            if kind == "string" and i >= first + 3 and toks[i - 1][1] == "(" and toks[i - 2][1] == "include" \
                    and toks[first][1] == "{":
                occs.append(Occ(tok.strip('"'), None, "include", pos.span(path, start, end), ci))
                continue
            if kind != "atom" or tok in _KEYWORDS or (tok == "include" and toks[first][1] == "{"):
                continue
            lit = i - 1 if i > first and toks[i - 1][1] == "~" else i  # strong negation belongs to the literal
            prev = toks[lit - 1][1] if lit > first else ""
            prev2 = toks[lit - 2][1] if lit - 1 > first else ""
            span = pos.span(path, start, end)
            arity = _arity(toks, i)
            if i == first + 1 and toks[first][1] == "@":
                occs.append(Occ(tok, None, "label", span, ci))
            elif tok.startswith("."):
                occs.append(Occ(tok, arity, "internal", span, ci))
            elif prev in ("!", "!!", "?") and prev2 in ("+", "-", "^") and lit - 2 == head:
                occs.append(Occ(tok, arity, "trigger", span, ci, "achieve" if prev == "!" else "test", prev2))
            elif prev in ("+", "-", "^") and lit - 1 == head and toks[first][1] != "{":
                occs.append(Occ(tok, arity, "trigger", span, ci, "belief", prev))
            elif prev == "!" and lit - 1 == first:
                occs.append(Occ(tok, arity, "initial", span, ci))
            elif prev in ("!", "!!"):
                occs.append(Occ(tok, arity, "goal", span, ci))
            elif prev == "?":
                occs.append(Occ(tok, arity, "test", span, ci))
            elif prev in _BELIEF_OPS:
                occs.append(Occ(tok, arity, "belief", span, ci))
            elif lit == first:
                occs.append(Occ(tok, arity, "head" if is_rule else "fact", span, ci))
            else:
                occs.append(Occ(tok, arity, "literal", span, ci))
    return Scan(occs, [(s, e) for _f, _l, s, e in clauses])
