"""``profeta fmt``: rewrite a ``.pfa`` file in its canonical layout.

The layout:

* one statement per line, indented by 4 spaces per ``def`` / ``if`` level;
* a plan that would pass :data:`WIDTH` columns puts each body item on its
  own line, ``]`` closing at the plan's indentation;
* single spaces around ``/``, ``&``, ``>>`` and ``=``, after ``,``; none
  inside ``( )``; a body is written ``[ a(), b() ]`` (``[]`` when empty),
  as in the paper; ``name/N`` in declarations;
* strings, numbers, guards and ``if`` conditions are kept as written;
* comments are kept (a comment inside a broken statement moves above it),
  runs of blank lines become one.

Formatting only moves whitespace and drops trailing commas, so it never
changes the IR; formatting twice gives the same text. A file with syntax
errors is not formatted.
"""

from __future__ import annotations

import re

from ..errors import Diagnostic
from .parser import parse

__all__ = ["format_text", "WIDTH"]

#: Longest line before a plan's body is broken over several lines.
WIDTH = 100

_TOKEN = re.compile(
    r"""
    (?P<STRING>\"\"\"(?:[^"\\]|\\.|"(?!""))*\"\"\"|'''(?:[^'\\]|\\.|'(?!''))*'''|"(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*')
  | (?P<LAMBDA>\(\s*lambda\s*:)
  | (?P<COMMENT>\#[^\n]*)
  | (?P<CONT>\\[ \t\f]*\r?\n)
  | (?P<NL>\r?\n)
  | (?P<WS>[ \t\f]+)
  | (?P<NUMBER>(?:\d[\d_]*(?:\.[\d_]*)?|\.\d[\d_]*)(?:[eE][+-]?\d+)?j?)
  | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<OP>>>|[()\[\],/&+\-=:.*])
    """,
    re.VERBOSE | re.DOTALL,
)

_DECL = {"belief", "singleton", "reactor", "goal", "action"}


def _lambda_end(text: str, start: int) -> int:
    """Index just after the ``)`` closing the guard that opens at ``start``."""
    depth = 0
    i = start
    n = len(text)
    while i < n:
        ch = text[i]
        if ch in "\"'":
            m = _TOKEN.match(text, i)
            if m and m.lastgroup == "STRING":
                i = m.end()
                continue
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    return n


def _tokens(text: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    i = 0
    n = len(text)
    while i < n:
        m = _TOKEN.match(text, i)
        if m is None:  # cannot happen for text that parses
            out.append(("OP", text[i]))
            i += 1
            continue
        kind = m.lastgroup
        if kind == "LAMBDA":
            end = _lambda_end(text, i)
            out.append(("GUARD", text[i:end]))
            i = end
            continue
        if kind == "NAME" and m.group() in ("if", "elif") and _first_on_line(out):
            out.append(("NAME", m.group()))
            j = m.end()
            k = text.find("\n", j)
            k = n if k < 0 else k
            line = text[j:k]
            colon = line.rfind(":") if "#" not in line else line[: _comment_start(line)].rfind(":")
            if colon >= 0:
                out.append(("COND", line[:colon].strip()))
                i = j + colon
                continue
            out.pop()  # no colon: not a block header (`elif (1,)` parses as a call): a plain name
        out.append((kind, m.group()))
        i = m.end()
    return out


def _comment_start(line: str) -> int:
    m = re.search(r"#", line)
    return m.start() if m else len(line)


def _first_on_line(out: list[tuple[str, str]]) -> bool:
    for kind, _ in reversed(out):
        if kind == "WS":
            continue
        return kind in ("NL",)
    return True


class _Stmt:
    __slots__ = ("indent", "tokens", "comments", "trailing")

    def __init__(self, indent: int):
        self.indent = indent
        self.tokens: list[tuple[str, str]] = []
        self.comments: list[str] = []
        self.trailing: str | None = None


def _statements(tokens: list[tuple[str, str]]) -> list:
    """Group tokens into lines: ("blank",), ("comment", indent, text) or ("stmt", _Stmt)."""
    items: list = []
    depth = 0
    cur: _Stmt | None = None
    indent = 0
    at_line_start = True
    pending_blank = 0
    for kind, value in tokens:
        if at_line_start:
            if kind == "WS":
                indent = len(value.expandtabs(8))
                continue
            at_line_start = False
        if kind == "NL":
            if cur is not None and depth > 0:
                continue
            if cur is not None:
                items.append(("stmt", cur))
                cur = None
            else:
                pending_blank += 1
                if pending_blank >= 1:
                    items.append(("blank",))
            at_line_start = True
            indent = 0
            continue
        if kind == "CONT":
            continue
        if kind == "WS":
            continue
        if kind == "COMMENT":
            if cur is None:
                items.append(("comment", indent, value.rstrip()))
                at_line_start = False
                pending_blank = -1
            elif depth > 0:
                cur.comments.append(value.rstrip())
            else:
                cur.trailing = value.rstrip()
            continue
        pending_blank = 0
        if cur is None:
            cur = _Stmt(indent)
        if value in ("(", "[") and kind == "OP":
            depth += 1
        elif value in (")", "]") and kind == "OP":
            depth = max(0, depth - 1)
        cur.tokens.append((kind, value))
    if cur is not None:
        items.append(("stmt", cur))
    return items


def _droppable_comma(tokens: list[tuple[str, str]], i: int) -> bool:
    """True for a comma right before a `]`, or before the `)` of a call."""
    if i + 1 >= len(tokens) or tokens[i + 1][1] not in (")", "]") or tokens[i + 1][0] != "OP":
        return False
    if tokens[i + 1][1] == "]":
        return True
    depth = 0
    for j in range(i, -1, -1):  # find the `(` this `)` closes
        kind, value = tokens[j]
        if kind != "OP":
            continue
        if value in (")", "]"):
            depth += 1
        elif value in ("(", "["):
            if depth == 0:
                return j > 0 and tokens[j - 1][0] == "NAME"
            depth -= 1
    return False


def _render(tokens: list[tuple[str, str]]) -> tuple[str, int | None]:
    """A statement's tokens as one line; also the offset of its body's ``[`` (None when none)."""
    out: list[str] = []
    first = tokens[0][1] if tokens else ""
    is_decl = first in _DECL
    body_at = None
    prev: tuple[str, str] | None = None
    stack: list[str] = []  # "body" or "plain" for each open bracket
    # Drop trailing commas before a closing bracket -- except in a tuple, where `(3,)` needs it.
    toks = [t for i, t in enumerate(tokens) if not (t == ("OP", ",") and _droppable_comma(tokens, i))]
    for i, (kind, value) in enumerate(toks):
        text = "".join(out)
        if kind == "OP":
            if value in (">>", "&", "="):
                out.append(" " + value + " ")
            elif value == "/":
                out.append("/" if is_decl else " / ")
            elif value == ",":
                nxt = toks[i + 1][1] if i + 1 < len(toks) else ""
                out.append("," if nxt == ")" else ", ")
            elif value == "[":
                is_body = prev is not None and prev[1] == ">>"
                stack.append("body" if is_body else "plain")
                if is_body:
                    body_at = len(text)
                nxt = toks[i + 1][1] if i + 1 < len(toks) else ""
                out.append("[" if nxt == "]" or not is_body else "[ ")
            elif value == "]":
                kind_open = stack.pop() if stack else "plain"
                if kind_open == "body" and prev is not None and prev[1] != "[":
                    out.append(" ]")
                else:
                    out.append("]")
            elif value == "(":
                stack.append("plain")
                out.append("(")
            elif value == ")":
                if stack:
                    stack.pop()
                out.append(")")
            elif value in ("+", "-"):
                if prev is None or prev[1] in ("(", "[", ",", ">>", "/", "&", "="):
                    out.append(value)
                else:
                    out.append(" " + value)
            elif value == ":":
                out.append(":")
            elif value in (".", "*"):
                out.append(value if value == "." else (" *" if prev and prev[1] == "import" else "*"))
            else:
                out.append(value)
        else:
            if prev is not None and prev[0] in ("NAME", "NUMBER", "STRING", "GUARD", "COND") and kind in (
                "NAME",
                "NUMBER",
                "STRING",
                "COND",
                "GUARD",
            ):
                out.append(" ")
            elif prev is not None and prev == ("OP", ")") and kind in ("NAME",):
                out.append(" ")
            out.append(value)
        prev = (kind, value)
    return "".join(out), body_at


def _broken(tokens: list[tuple[str, str]], indent: str) -> list[str]:
    """A plan with its body items on lines of their own."""
    line, body_at = _render(tokens)
    # Find the body's tokens: after the ``>>`` followed by ``[``.
    start = None
    for i in range(len(tokens) - 1):
        if tokens[i][1] == ">>" and tokens[i + 1][1] == "[":
            start = i + 1
            break
    if start is None or tokens[-1][1] != "]":
        return [indent + line]
    head, _ = _render(tokens[: start + 1])
    items: list[list[tuple[str, str]]] = [[]]
    depth = 0
    for kind, value in tokens[start + 1 : -1]:
        if kind == "OP" and value in "([":
            depth += 1
        elif kind == "OP" and value in ")]":
            depth -= 1
        if depth == 0 and (kind, value) == ("OP", ","):
            items.append([])
            continue
        items[-1].append((kind, value))
    items = [i for i in items if i]
    if not items:
        return [indent + line]
    out = [indent + head.rstrip()]
    for k, item in enumerate(items):
        text, _ = _render(item)
        out.append(indent + "    " + text + ("," if k < len(items) - 1 else ""))
    out.append(indent + "]")
    return out


def format_text(text: str, path: str = "<string>") -> tuple[str | None, list[Diagnostic]]:
    """``text`` in canonical layout, or (None, syntax errors) when it does not parse."""
    tree, diags = parse(text, path)
    if diags or tree is None:
        return None, diags
    tokens = _tokens(text if text.endswith("\n") else text + "\n")
    items = _statements(tokens)
    lines: list[str] = []
    # Indentation levels: a stack of the original indents of open blocks.
    levels: list[int] = [0]
    pending_comments: list[tuple[int, str]] = []

    def level_for(indent: int) -> int:
        while len(levels) > 1 and indent < levels[-1]:
            levels.pop()
        if indent > levels[-1]:
            levels.append(indent)
        return len(levels) - 1

    blank_pending = False
    for item in items:
        if item[0] == "blank":
            if lines or pending_comments:
                blank_pending = True
            continue
        if item[0] == "comment":
            if blank_pending:
                pending_comments.append((-1, ""))
                blank_pending = False
            pending_comments.append((item[1], item[2]))
            continue
        stmt: _Stmt = item[1]
        level = level_for(stmt.indent)
        ind = "    " * level
        if blank_pending and lines:
            lines.append("")
        blank_pending = False
        for orig, comment in pending_comments:
            if orig == -1:
                if lines and lines[-1] != "":
                    lines.append("")
                continue
            lines.append(ind + comment)
        pending_comments = []
        for comment in stmt.comments:
            lines.append(ind + comment)
        rendered, _ = _render(stmt.tokens)
        trailing = "  " + stmt.trailing if stmt.trailing else ""
        if len(ind + rendered) > WIDTH and any(v == ">>" for _, v in stmt.tokens):
            # (Only the statement's own length decides, so that a second run decides the same;
            # a trailing comment of a broken statement moves above it.)
            if stmt.trailing:
                lines.append(ind + stmt.trailing)
            lines.extend(_broken(stmt.tokens, ind))
        else:
            lines.append(ind + rendered + trailing)
    for orig, comment in pending_comments:
        if orig == -1:
            if lines and lines[-1] != "":
                lines.append("")
            continue
        lines.append(comment)
    while lines and lines[-1] == "":
        lines.pop()
    while lines and lines[0] == "":
        lines.pop(0)
    return "\n".join(lines) + "\n", []
