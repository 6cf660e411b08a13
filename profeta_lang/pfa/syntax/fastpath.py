"""A fast path through the parser for the commonest lines: a plan or a declaration on one line at the top level.

Lark's LALR parser costs a few microseconds per token; a 10,000-plan file
has hundreds of thousands. This module reads a plan line such as

    g("X") / (level("X", "L") & (lambda: L < 3)) >> [ "Y = X + 1", h("Y") ]

with one regular expression (a guard's end found by :func:`.scanner.guard_end`,
as for Lark) and a small recursive-descent parser (declarations such as
``goal g/1, h/2`` too), and builds its nodes as the transformer Lark calls
would (the same functions and methods: the nodes and their spans are the same). It only ever says "this line is
a plan, here it is" or "not sure": anything unusual (keywords, triple
quotes, continuations, unbalanced brackets, a literal Python rejects, a
shape the grammar does not allow) is left to Lark, and a file in which
Lark finds any error is parsed again by Lark alone, so diagnostics never
depend on this module.
"""

from __future__ import annotations

import re
from typing import Any

from lark import Token

from ...core.ir import Span
from .nodes import (
    _Decl,
    _DeclItem,
    _Name,
    _span,
    call_node,
    number_node,
    signed_node,
    string_node,
)
from .scanner import _GUARD_HEAD, MAX_NESTING, guard_end

__all__ = ["plan_lines"]

# One line's tokens, each with the blanks before it, in the order Lark's
# priorities would pick them: strings, names, numbers, ">>", a comment, else
# one character. No groups: one findall call cuts the text up to the next
# guard (_GUARD_HEAD; the scanner finds its end) in C, and a piece's first
# character after its blanks says what it is (_KIND).
_PIECE = re.compile(
    r"""
    [\t\ \f]*
    (?:
      "[^"\\\n]*(?:\\.[^"\\\n]*)*"
    | '[^'\\\n]*(?:\\.[^'\\\n]*)*'
    | [A-Za-z_][A-Za-z0-9_]*
    | (?:\d[\d_]*(?:\.[\d_]*)?|\.\d[\d_]*)(?:[eE][+-]?\d+)?j?
    | >>
    | \#.*
    | .
    )
    """,
    re.VERBOSE,
)
_BLANKS = "\t \f"

_BLANK, _GUARD, _STRING, _NAME, _NUMBER, _OP, _SIGN, _COMMENT = range(8)
_KIND = {c: _BLANK for c in _BLANKS}
_KIND.update({c: _STRING for c in "\"'"})
_KIND.update({c: _NAME for c in "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz_"})
_KIND.update({c: _NUMBER for c in "0123456789."})
_KIND.update({c: _OP for c in "()[],/&>"})
_KIND.update({"+": _SIGN, "-": _SIGN, "#": _COMMENT})

# Names the grammar uses as keywords: a line holding one is left to Lark.
_KEYWORDS = frozenset(
    "PROFETA accept achieve action as belief believe const def elif else from goal if import include "
    "lambda not option pass reactor rule sensor singleton stage".split()
)


class _NotAPlan(Exception):
    """The line is not a plain one-line plan (or is wrong): Lark decides."""


def _tokens(text: str, line: int, path: str, pos: int = 0) -> list[tuple]:
    """``(kind, value, column, span)`` of each token from ``pos`` on; punctuation's kind is itself.

    Strings, numbers and names come with their span (file ``path``), the
    others with None (the reader makes a Lark token of those it keeps).
    """
    out = []
    append = out.append
    kinds = _KIND
    end = len(text)
    while True:
        col = pos + 1
        # Cut up to the next guard's head only: Python is inside it. (A head inside a string cuts
        # the string, an unclosed quote below: Lark decides. Inside a comment, the line ends there.)
        head = _GUARD_HEAD.search(text, pos)
        stop = head.start() if head is not None else end
        for piece in _PIECE.findall(text, pos, stop):
            kind = kinds.get(piece[0])
            if kind is _BLANK:
                token = piece.lstrip(_BLANKS)
                if not token:  # blanks before the cut (a blank taken as "any character")
                    break
                col += len(piece) - len(token)
                piece = token
                kind = kinds.get(piece[0])
            if kind is _OP:
                if piece == ">":
                    raise _NotAPlan
                append((piece, piece, col, None))
            elif kind is _STRING:
                if len(piece) == 1:  # an unclosed quote
                    raise _NotAPlan
                append(("STRING", piece, col, _span(path, line, col, line, col + len(piece))))
            elif kind is _NAME:
                if piece in _KEYWORDS:
                    raise _NotAPlan
                append(("NAME", piece, col, _span(path, line, col, line, col + len(piece))))
            elif kind is _NUMBER:
                if piece == ".":
                    raise _NotAPlan
                append(("NUMBER", piece, col, _span(path, line, col, line, col + len(piece))))
            elif kind is _SIGN:
                append(("SIGN", piece, col, None))
            elif kind is _COMMENT:
                return out
            else:
                raise _NotAPlan
            col += len(piece)
        if head is None:
            return out
        close = guard_end(text, stop)  # the guard's end, as the scanner finds it for Lark
        if close is None:
            raise _NotAPlan
        append(("LAMBDA", text[stop:close], stop + 1, None))
        pos = close


# Lark's Token constructor without its check for a deprecated keyword argument.
_new_token = getattr(Token, "_future_new", Token)


class _Reader:
    """Recursive descent over one line's tokens, building the nodes Lark's transformer would.

    Strings, numbers, names and calls (nearly every token) are built from the
    token's text and span by the functions the transformer uses too
    (:func:`.nodes.string_node` and the like), without a Lark token; the rarer
    shapes go through the transformer's own methods, with a token.
    """

    __slots__ = ("toks", "kinds", "i", "t", "path", "line", "depth")

    def __init__(self, toks: list[tuple], transformer: Any, line: int):
        self.toks = toks
        self.kinds = [t[0] for t in toks] + [None, None]  # peek past the end: None
        self.i = 0
        self.t = transformer
        self.path = transformer.path
        self.line = line
        self.depth = 0  # brackets of values open

    def skip(self, kind: str) -> None:
        """Step over a punctuation token, which must be a ``kind``."""
        if self.kinds[self.i] != kind:
            raise _NotAPlan
        self.i += 1

    def take(self, kind: str) -> Token:
        """The next token, which must be a ``kind``, as the Lark token the transformer expects."""
        i = self.i
        if self.kinds[i] != kind:
            raise _NotAPlan
        _, value, col, _ = self.toks[i]
        self.i = i + 1
        line = self.line
        return _new_token(kind, value, None, line, col, line, col + len(value))

    def text(self) -> tuple[str, Span]:
        """The next token's text and span (a string, number or name: its kind already looked at), stepping over it.

        (:meth:`value`, :meth:`values`, :meth:`item` and :meth:`call`, which read most tokens, do the same inline.)
        """
        _, value, _, span = self.toks[self.i]
        self.i += 1
        return value, span

    def plan(self) -> Any:
        t = self.t
        if self.kinds[0] == "SIGN":  # what the transformer's trigger() makes, without a Lark token
            _, sign, col, _ = self.toks[0]
            self.i = 1
            line = self.line
            trigger = (sign, self.call(), _span(self.path, line, col, line, col + len(sign)))
        else:
            trigger = t.trigger([self.call()])
        children = [trigger]
        kinds = self.kinds
        if kinds[self.i] == "/":
            self.i += 1
            children.append(self.context())
        self.skip(">>")
        if kinds[self.i] == "NAME":
            children.append(_Name(*self.text()))
        else:
            self.skip("[")
            items = []
            while kinds[self.i] != "]":
                items.append(self.item())
                kind = kinds[self.i]
                if kind == ",":
                    self.i += 1
                elif kind != "]":
                    raise _NotAPlan
            self.i += 1
            children.append(t.body_list(items))
        if self.i != len(self.toks):
            raise _NotAPlan
        return t.plan(children)

    def declaration(self, kind: str) -> Any:
        """The items of ``kind name/N, name, ...`` (the tokens start after the keyword)."""
        kinds = self.kinds
        items = []
        while True:
            if kinds[self.i] != "NAME":
                raise _NotAPlan
            name, span = self.text()
            if kinds[self.i] == "/":
                self.i += 1
                if kinds[self.i] != "NUMBER":
                    raise _NotAPlan
                arity = self.toks[self.i][1]
                self.i += 1
                items.append(_DeclItem(name, int(arity) if arity.isdigit() else -1, span))
            else:
                items.append(_DeclItem(name, None, span))
            if self.i == len(self.toks):
                break
            self.skip(",")
        line = self.line
        return _Decl(kind, tuple(items), _span(self.path, line, 1, line, 1 + len(kind)))

    def context(self) -> Any:
        conds = [self.cond()]
        while self.kinds[self.i] == "&":
            self.i += 1
            conds.append(self.cond())
        return self.t.conj(conds)

    def cond(self) -> Any:
        kind = self.kinds[self.i]
        if kind == "LAMBDA":
            return self.t.guard([self.take("LAMBDA")])
        if kind == "NAME":
            return self.call()
        if kind == "(":
            self.i += 1
            inner = self.context()
            self.skip(")")
            return inner
        raise _NotAPlan

    def item(self) -> Any:
        kind = self.kinds[self.i]
        if kind == "STRING" or kind == "NAME":  # a statement, a call or a bare name: read as values are
            return self.value()
        if kind == "SIGN":  # +b(...) or -b(...); a signed number is no step
            return self.signed()
        raise _NotAPlan

    def signed(self) -> Any:
        """``+call`` or ``-call`` (the next token is the sign), as the transformer's signed() makes it."""
        _, sign, col, _ = self.toks[self.i]
        self.i += 1
        return signed_node(self.path, sign, self.line, col, self.call())

    def call(self) -> Any:
        i = self.i
        if self.kinds[i] != "NAME" or self.kinds[i + 1] != "(":
            raise _NotAPlan
        _, name, _, span = self.toks[i]
        self.i = i + 2
        return call_node(self.path, name, span, tuple(self.values(")")))

    def values(self, close: str) -> list:
        self.depth += 1
        if self.depth > MAX_NESTING // 2:
            raise _NotAPlan  # deep values: the scanner decides whether they are too deep
        kinds = self.kinds
        toks = self.toks
        value = self.value
        out = []
        while True:
            i = self.i
            kind = kinds[i]
            if kind == "STRING":  # the commonest argument: what value() does, without its call
                tok = toks[i]
                out.append(string_node(tok[1], tok[3]))
                self.i = i = i + 1
            elif kind == close:
                break
            else:
                out.append(value())
                i = self.i
            kind = kinds[i]
            if kind == ",":
                self.i += 1
            elif kind != close:
                raise _NotAPlan
        self.i += 1
        self.depth -= 1
        return out

    def value(self) -> Any:
        i = self.i
        kind = self.kinds[i]
        if kind == "STRING":
            self.i = i + 1
            tok = self.toks[i]
            return string_node(tok[1], tok[3])
        if kind == "NUMBER":
            self.i = i + 1
            tok = self.toks[i]
            return number_node(tok[1], tok[3])
        if kind == "NAME":
            if self.kinds[i + 1] == "(":
                return self.call()
            self.i = i + 1
            tok = self.toks[i]
            return _Name(tok[1], tok[3])
        t = self.t
        if kind == "SIGN":
            if self.kinds[i + 1] == "NUMBER":
                sign = self.take("SIGN")
                return t.signed_number([sign, self.take("NUMBER")])
            return self.signed()
        if kind == "[":
            self.i += 1
            return t.list(self.values("]"))
        if kind == "(":
            self.i += 1
            if self.kinds[self.i] == ")":
                self.i += 1
                return t.tuple([])
            self.depth += 1
            if self.depth > MAX_NESTING // 2:
                raise _NotAPlan
            first = self.value()
            self.depth -= 1
            self.skip(",")  # a tuple needs its comma
            return t.tuple([first, *self.values(")")])
        raise _NotAPlan


def _opens_text(text: str) -> bool:
    """True when ``text`` may go on past its end: a triple quote, or a backslash ending the line."""
    return "'''" in text or '"""' in text or text.rstrip().endswith("\\")


def _depth_change(text: str) -> int | None:
    """How much ``text`` opens brackets, strings and comments aside; None when unsure."""
    if _opens_text(text):
        return None
    if '"' in text or "'" in text or "#" in text:
        text = _STRIP.sub("", text)
        if '"' in text or "'" in text:
            return None
    return text.count("(") + text.count("[") - text.count(")") - text.count("]")


_STRIP = re.compile(r""""(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*'|\#.*""")
_PLAN_START = re.compile(r"[+\-A-Za-z_]")
_DECLARATION = re.compile(r"(belief|singleton|reactor|goal|action)[\t \f]+")


def _read_line(text: str, number: int, path: str, transformer: Any) -> Any:
    """The node of a line (at column 0, outside brackets) that is a whole plan or declaration, else None."""
    try:
        if ">>" in text and _PLAN_START.match(text):
            return _Reader(_tokens(text, number, path), transformer, number).plan()
        head = _DECLARATION.match(text)
        if head is not None:
            return _Reader(_tokens(text, number, path, head.end()), transformer, number).declaration(head.group(1))
    except _NotAPlan:
        pass
    except Exception:  # a literal Python rejects, say: Lark reports it
        pass
    return None


def plan_lines(lines: list[str], transformer: Any) -> dict[int, Any]:
    """``{line number: node}`` for the lines that are one-line top-level plans or declarations.

    A line qualifies when it starts at column 0 outside any bracket, holds
    ``>>`` and reads as a whole plan (or starts with a declaration's keyword
    and reads as a whole declaration), and the next line that holds code is
    not indented (so taking it out cannot change what Lark makes of the rest).
    """
    found: dict[int, Any] = {}
    depth = 0
    pending: tuple[int, Any] | None = None  # a plan waiting to see the next code line
    path = transformer.path
    for number, text in enumerate(lines, 1):
        code = text.strip()
        if not code or code[0] == "#":
            continue
        if pending is not None:
            if text[0] not in " \t":
                found[pending[0]] = pending[1]
            pending = None
        if depth == 0 and "\r" not in text and not _opens_text(text):
            node = _read_line(text, number, path, transformer)
            if node is not None:
                # A whole plan or declaration: its brackets close on the line and its
                # quotes are its strings', so the depth stays 0 (no need to count).
                pending = (number, node)
                continue
        change = _depth_change(text)
        if change is None:
            return {}  # a multi-line string or a continuation: let Lark have it all
        depth += change
        if depth < 0:
            return {}
    if pending is not None:
        found[pending[0]] = pending[1]
    return found
