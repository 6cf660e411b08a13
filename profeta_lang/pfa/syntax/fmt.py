"""``profeta fmt``: rewrite a ``.pfa`` file in its canonical layout.

The layout:

* one statement per line, indented by 4 spaces per ``def`` / ``if`` level;
* a plan that would pass :data:`WIDTH` columns puts each body item on its
  own line, ``]`` closing at the plan's indentation; if its head (trigger,
  context, ``>> [``) is still too long, the context is wrapped before each
  top-level ``&`` and ``|``, the continuation lines indented by
  :data:`CONTEXT_INDENT`; a rule that long is wrapped so after its ``:-``;
* single spaces around ``/``, ``&``, ``|``, ``:-``, ``>>`` and ``=``, after
  ``,`` and after ``not``; none inside ``( )``; every list is written like a body, ``[ a(), b() ]``
  (``[]`` when empty), as in the paper; ``name/N`` in declarations and ``accept`` lines;
* strings, numbers, guards and ``if`` conditions are kept as written;
* comments are kept (a comment inside a broken statement moves above it),
  runs of blank lines become one, and the blank line after a header
  comment stays.

Formatting only moves whitespace (and backslash continuations) and drops
trailing commas, so it never changes the IR; formatting twice gives the
same text. A file with syntax errors is not formatted. Every step is linear
in the length of the file: a line of a megabyte formats in about a second.
"""

from __future__ import annotations

import re

from ...core.errors import Diagnostic, Severity
from .parser import parse
from .scanner import scan
from .source import strip_bom

__all__ = ["format_text", "WIDTH", "CONTEXT_INDENT"]

#: Longest line before a plan's body (and then its context) is broken over several lines.
WIDTH = 100

#: Indentation of a wrapped context's continuation lines, past the plan's own.
CONTEXT_INDENT = " " * 8

_TOKEN = re.compile(
    r"""
    (?P<STRING>\"\"\"(?:[^"\\]|\\.|"(?!""))*\"\"\"|'''(?:[^'\\]|\\.|'(?!''))*'''|"(?:[^"\\\n]|\\.)*"|'(?:[^'\\\n]|\\.)*')
  | (?P<COMMENT>\#[^\n]*)
  | (?P<CONT>\\[ \t\f]*\r?\n)
  | (?P<NL>\r?\n)
  | (?P<WS>[ \t\f]+)
  | (?P<NUMBER>(?:\d[\d_]*(?:\.[\d_]*)?|\.\d[\d_]*)(?:[eE][+-]?\d+)?j?)
  | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<OP>>>|->|<-|:-|[()\[\],/&|+\-=:.*])
    """,
    re.VERBOSE | re.DOTALL,
)

#: Lines whose ``/`` is only ever ``name/N``: declarations, and ``accept`` lines, which name declared entities.
_DECL = {"belief", "singleton", "reactor", "goal", "action", "accept"}

Tok = tuple[str, str]


def _tokens(text: str) -> list[Tok]:
    """``(kind, text)`` of every token; a guard and an ``if`` condition are one token each (``GUARD``, ``COND``)."""
    found = scan(text)
    guards, conditions = found.guards, found.conditions
    out: list[Tok] = []
    i = 0
    n = len(text)
    match = _TOKEN.match
    while i < n:
        end = guards.get(i)
        if end is not None:
            out.append(("GUARD", text[i:end]))
            i = end
            continue
        end = conditions.get(i)
        if end is not None:
            out.append(("COND", text[i:end].strip()))
            i = end
            continue
        m = match(text, i)
        if m is None:  # cannot happen for text that parses
            out.append(("OP", text[i]))
            i += 1
            continue
        out.append((m.lastgroup, m.group()))  # type: ignore[arg-type]
        i = m.end()
    return out


class _Stmt:
    __slots__ = ("indent", "tokens", "comments", "trailing")

    def __init__(self, indent: int):
        self.indent = indent
        self.tokens: list[Tok] = []
        self.comments: list[str] = []
        self.trailing: str | None = None


def _statements(tokens: list[Tok]) -> list:
    """Group tokens into lines: ("blank",), ("comment", indent, text) or ("stmt", _Stmt)."""
    items: list = []
    depth = 0
    cur: _Stmt | None = None
    indent = 0
    at_line_start = True
    after_comment = False  # the newline ending a comment line is not a blank line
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
            elif after_comment:
                after_comment = False
            else:
                items.append(("blank",))
            at_line_start = True
            indent = 0
            continue
        if kind in ("CONT", "WS"):
            continue
        if kind == "COMMENT":
            if cur is None:
                items.append(("comment", indent, value.rstrip()))
                after_comment = True
            elif depth > 0:
                cur.comments.append(value.rstrip())
            else:
                cur.trailing = value.rstrip()
            continue
        if cur is None:
            cur = _Stmt(indent)
        if kind == "OP" and value in ("(", "["):
            depth += 1
        elif kind == "OP" and value in (")", "]"):
            depth = max(0, depth - 1)
        cur.tokens.append((kind, value))
    if cur is not None:
        items.append(("stmt", cur))
    return items


def _partners(tokens: list[Tok]) -> dict[int, int]:
    """For each closing bracket's index, the index of the bracket it closes (one pass)."""
    out: dict[int, int] = {}
    stack: list[int] = []
    for i, (kind, value) in enumerate(tokens):
        if kind != "OP":
            continue
        if value in ("(", "["):
            stack.append(i)
        elif value in (")", "]") and stack:
            out[i] = stack.pop()
    return out


def _without_trailing_commas(tokens: list[Tok]) -> list[Tok]:
    """Drop a comma right before a ``]``, or before the ``)`` of a call; not in a tuple, where ``(3,)`` needs it."""
    partners = _partners(tokens)
    out = []
    last = len(tokens) - 1
    for i, tok in enumerate(tokens):
        if tok == ("OP", ",") and i < last and tokens[i + 1][0] == "OP":
            closer = tokens[i + 1][1]
            if closer == "]":
                continue
            if closer == ")":
                opener = partners.get(i + 1)
                if opener is not None and opener > 0 and tokens[opener - 1][0] == "NAME":
                    continue
        out.append(tok)
    return out


_WORDS = ("NAME", "NUMBER", "STRING", "GUARD", "COND")
_BEFORE_A_SIGN = ("(", "[", ",", ">>", "/", "&", "|", "=")


def _render(tokens: list[Tok]) -> str:
    """A statement's tokens as one line, in the canonical spacing."""
    out: list[str] = []
    is_decl = bool(tokens) and tokens[0][1] in _DECL
    is_ros2 = bool(tokens) and tokens[0] == ("NAME", "ros2")  # `pkg/msg/Type`, `linear.x`, ` -> `, ` <- `
    prev: Tok | None = None
    toks = _without_trailing_commas(tokens)
    last = len(toks) - 1

    def not_ok(i: int) -> bool:  # `not` where a condition starts: after `/`, `&`, `|`, `(`, `:-` or `not`
        return i > 0 and toks[i - 1][1] in ("/", "&", "|", "(", ":-", "not")
    for i, (kind, value) in enumerate(toks):
        if kind == "OP":
            if value in (">>", "&", "=", "|", ":-"):
                out.append(" " + value + " ")
            elif value == "/":
                out.append("/" if is_decl or is_ros2 else " / ")
            elif value in ("->", "<-"):
                out.append(" " + value + " ")
            elif value == ",":
                out.append("," if i < last and toks[i + 1] == ("OP", ")") else ", ")
            elif value == "[":
                out.append("[" if i < last and toks[i + 1] == ("OP", "]") else "[ ")
            elif value == "]":
                out.append("]" if prev == ("OP", "[") else " ]")
            elif value in ("+", "-"):
                out.append(value if prev is None or prev[1] in _BEFORE_A_SIGN else " " + value)
            elif value == "*":
                out.append(" *" if prev is not None and prev[1] == "import" else "*")
            else:
                out.append(value)
        else:
            if prev is not None and ((prev[0] in _WORDS and kind in _WORDS) or (prev == ("OP", ")") and kind == "NAME")):
                out.append(" ")
            out.append(value)
            if kind == "NAME" and value == "not" and i < last and toks[i + 1] == ("OP", "(") and not_ok(i):
                out.append(" ")  # `not (a & b)`: a negation, not a call
        prev = (kind, value)
    return "".join(out)


def _outside_brackets(tokens: list[Tok]):
    """Each token with True when it stands outside every bracket (a bracket closing to the top level too)."""
    level = 0
    for tok in tokens:
        kind, value = tok
        if kind == "OP" and value in ("(", "["):
            level += 1
        elif kind == "OP" and value in (")", "]"):
            level -= 1
        yield tok, level == 0


def _split_at(tokens: list[Tok], sep: Tok) -> list[list[Tok]]:
    """``tokens`` cut at each ``sep`` outside brackets."""
    parts: list[list[Tok]] = [[]]
    for tok, outside in _outside_brackets(tokens):
        if outside and tok == sep:
            parts.append([])
        else:
            parts[-1].append(tok)
    return parts


def _conditions(tokens: list[Tok]) -> list[tuple[str, list[Tok]]]:
    """A context's conditions outside brackets, each with the ``&`` or ``|`` before it (``""`` for the first)."""
    out: list[tuple[str, list[Tok]]] = [("", [])]
    for tok, outside in _outside_brackets(tokens):
        if outside and tok[0] == "OP" and tok[1] in ("&", "|"):
            out.append((tok[1], []))
        else:
            out[-1][1].append(tok)
    return out


def _rule_lines(tokens: list[Tok], indent: str) -> list[str]:
    """A rule too long for one line: its body wrapped before each ``&`` and ``|`` outside brackets, with ``\\``."""
    arrow = next((i for i, tok in enumerate(tokens) if tok == ("OP", ":-")), None)
    if arrow is None:
        return [indent + _render(tokens)]
    parts = _conditions(tokens[arrow + 1 :])
    if len(parts) < 2:
        return [indent + _render(tokens)]
    lines = [indent + _render(tokens[: arrow + 1]).rstrip() + " " + _render(parts[0][1])]
    for op, part in parts[1:]:
        lines[-1] += " \\"
        lines.append(indent + CONTEXT_INDENT + op + " " + _render(part))
    return lines


def _head_lines(head: list[Tok], indent: str) -> list[str]:
    """A plan's head (trigger, context, ``>>`` and a body's ``[``), its context wrapped before each ``&`` if too long."""
    line = _render(head)
    parts = _split_at(head, ("OP", "/"))
    if len(indent + line) <= WIDTH or len(parts) != 2:
        return [indent + line]
    trigger, rest = parts
    arrows = [i for i, tok in enumerate(rest) if tok == ("OP", ">>")]
    if not arrows:
        return [indent + line]
    context, tail = rest[: arrows[-1]], rest[arrows[-1] :]
    # A context in one pair of brackets breaks inside them; a bare one needs `\` at the end of its lines.
    grouped = len(context) > 2 and context[0] == ("OP", "(") and _partners(context).get(len(context) - 1) == 0
    conditions = _conditions(context[1:-1] if grouped else context)
    if len(conditions) < 2:
        return [indent + line]
    texts = [_render(c) for _, c in conditions]
    texts[0] = _render(trigger) + " / " + ("(" if grouped else "") + texts[0]
    texts[-1] += (")" if grouped else "") + " " + _render(tail).lstrip()
    joint = "" if grouped else " \\"
    lines = [indent + texts[0] + joint]
    for k, text in enumerate(texts[1:], 1):
        lines.append(indent + CONTEXT_INDENT + conditions[k][0] + " " + text + (joint if k < len(texts) - 1 else ""))
    return lines


def _broken(tokens: list[Tok], indent: str) -> list[str]:
    """A plan too long for one line: each body item on a line of its own, the context wrapped if need be."""
    start = None
    for i in range(len(tokens) - 1):
        if tokens[i][1] == ">>" and tokens[i + 1][1] == "[":
            start = i + 1
            break
    if start is None or tokens[-1][1] != "]":
        return _head_lines(tokens, indent)
    items = [item for item in _split_at(tokens[start + 1 : -1], ("OP", ",")) if item]
    if not items:
        return _head_lines(tokens, indent)
    out = _head_lines(tokens[: start + 1], indent)
    out[-1] = out[-1].rstrip()
    last = len(items) - 1
    for k, item in enumerate(items):
        out.append(indent + "    " + _render(item) + ("," if k < last else ""))
    out.append(indent + "]")
    return out


def format_text(text: str, path: str = "<string>") -> tuple[str | None, list[Diagnostic]]:
    """``text`` in canonical layout, or (None, syntax errors) when it does not parse.

    A byte-order mark at the start is dropped (the command puts it back
    when it writes the file).
    """
    text = strip_bom(text)
    tree, diags = parse(text, path)
    errors = [d for d in diags if d.severity is Severity.ERROR]
    if errors or tree is None:
        return None, errors
    items = _statements(_tokens(text if text.endswith("\n") else text + "\n"))
    lines: list[str] = []
    # Indentation levels: a stack of the original indents of open blocks.
    levels: list[int] = [0]
    # Comments take the indentation of the statement after them: they wait for it.
    # A blank line among them waits too, as None.
    pending: list[tuple[int, str] | None] = []

    def level_for(indent: int) -> int:
        while len(levels) > 1 and indent < levels[-1]:
            levels.pop()
        if indent > levels[-1]:
            levels.append(indent)
        return len(levels) - 1

    def blank() -> None:
        if lines and lines[-1] != "":
            lines.append("")

    def flush(ind: str) -> None:
        for entry in pending:
            if entry is None:
                blank()
            else:
                lines.append(ind + entry[1])
        pending.clear()

    for item in items:
        if item[0] == "blank":
            if lines or pending:
                pending.append(None)
            continue
        if item[0] == "comment":
            pending.append((item[1], item[2]))
            continue
        stmt: _Stmt = item[1]
        ind = "    " * level_for(stmt.indent)
        flush(ind)
        lines.extend(ind + comment for comment in stmt.comments)
        rendered = _render(stmt.tokens)
        if len(ind + rendered) > WIDTH and stmt.tokens[0] == ("NAME", "rule"):
            if stmt.trailing:
                lines.append(ind + stmt.trailing)
            lines.extend(_rule_lines(stmt.tokens, ind))
        elif len(ind + rendered) > WIDTH and any(v == ">>" for _, v in stmt.tokens):
            # (Only the statement's own length decides, so that a second run decides the same;
            # a trailing comment of a broken statement moves above it.)
            if stmt.trailing:
                lines.append(ind + stmt.trailing)
            lines.extend(_broken(stmt.tokens, ind))
        else:
            lines.append(ind + rendered + ("  " + stmt.trailing if stmt.trailing else ""))
    flush("")
    while lines and lines[-1] == "":
        lines.pop()
    return "\n".join(lines) + "\n", []
