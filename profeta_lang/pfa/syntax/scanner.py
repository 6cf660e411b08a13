"""Where strings, brackets, guards and ``if`` conditions end: what the grammar's regexes cannot see.

A guard ``(lambda: <python>)`` and an ``if <python>:`` condition hold
Python, which may nest brackets to any depth and hold ``:`` (slices,
dicts, lambdas), so no regular expression can find where they end. This
module scans a file once, linearly, honouring strings (single, triple,
escaped quotes), comments, backslash continuations and brackets, and
reports:

* the extent of every closed guard and every ``if``/``elif`` condition,
  which the parser hands to Lark as opaque placeholder tokens
  (:func:`mask`), so that Lark never looks inside the Python;
* what no later step could say well: a string never closed (at its
  quote), a bracket a later statement shows was never closed, brackets
  nested deeper than :data:`MAX_NESTING`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

__all__ = [
    "MAX_NESTING",
    "Problem",
    "Scan",
    "scan",
    "mask",
    "guard_end",
    "GUARD_OPEN",
    "GUARD_FILL",
    "GUARD_CLOSE",
    "COND_FILL",
]

#: Deepest nesting of brackets in a .pfa value (Python's own parser stops at 200).
MAX_NESTING = 100

# Placeholder characters: a masked guard is GUARD_OPEN, GUARD_FILL... (newlines kept), GUARD_CLOSE;
# a masked condition is COND_FILL... . The grammar's LAMBDA and PYCOND terminals match exactly these.
GUARD_OPEN, GUARD_FILL, GUARD_CLOSE, COND_FILL = "\x01", "\x02", "\x03", "\x04"

_GUARD_HEAD = re.compile(r"\(\s*lambda\s*:")
# The next character the scanner must look at: quotes, comments, brackets, line ends, backslashes.
_EVENT = re.compile(r"""["'#()\[\]{}\n\\]""")
_STRINGS = {
    '"""': re.compile(r'"""(?:[^"\\]|\\.|"(?!""))*"""', re.S),
    "'''": re.compile(r"'''(?:[^'\\]|\\.|'(?!''))*'''", re.S),
    '"': re.compile(r'"(?:[^"\\\n]|\\.)*"', re.S),
    "'": re.compile(r"'(?:[^'\\\n]|\\.)*'", re.S),
}
_STMT_START = re.compile(r"[+\-]?\s*[A-Za-z_]")
_BLOCK_HEAD = re.compile(r"(?:if|elif)\b[ \t\f]*")
_CONTINUATION = re.compile(r"\\[ \t\f]*\r?\n")
_OPEN = {"(": ")", "[": "]", "{": "}"}
_CLOSE = {")": "(", "]": "[", "}": "{"}


@dataclass(frozen=True, slots=True)
class Problem:
    """A mistake found by the scan: ``kind`` is "string", "bracket", "guard" or "depth"; 1-based position."""

    kind: str
    line: int
    column: int
    text: str  # the quote or bracket


@dataclass(slots=True)
class Scan:
    """What :func:`scan` found; extents are ``{start offset: end offset}`` (end exclusive)."""

    guards: dict[int, int] = field(default_factory=dict)
    conditions: dict[int, int] = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)


def _string_at(text: str, pos: int) -> tuple[str, int | None]:
    """The quote that opens at ``pos`` and the end of its string (None: never closed)."""
    quote = text[pos : pos + 3] if text.startswith(text[pos] * 3, pos) else text[pos]
    m = _STRINGS[quote].match(text, pos)
    return quote, (m.end() if m else None)


def _python_end(text: str, pos: int, stop: int, depth: int, colon: bool) -> int | None:
    """Scan Python from ``pos`` to ``stop`` (strings, brackets, comments).

    With ``colon`` False: the index just after the ``)`` that brings
    ``depth`` to 0 (a guard's end). With ``colon`` True: the index of the
    last ``:`` at depth 0 after which only blanks or a comment follow (an
    ``if`` header's colon). None when there is none.
    """
    found = None
    i = pos
    while i < stop:
        ch = text[i]
        if ch in "\"'":
            _, end = _string_at(text, i)
            if end is None or end > stop:
                return None
            i = end
            continue
        if ch == "#":
            break
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
            if depth < 0:
                return None
            if depth == 0 and not colon:
                return i + 1
        elif ch == ":" and colon and depth == 0 and text[i + 1 : i + 2] != "=":
            rest = text[i + 1 : stop].lstrip(" \t\f\r")
            if not rest or rest[0] == "#":
                found = i
        i += 1
    return found


def guard_end(line: str, start: int) -> int | None:
    """End (exclusive) of the guard whose ``(lambda:`` opens at ``start`` on one line; None when not closed there."""
    m = _GUARD_HEAD.match(line, start)
    if m is None:
        return None
    return _python_end(line, m.end(), len(line), 1, False)


def scan(text: str) -> Scan:
    """Scan ``text`` once; see the module's docstring for what is reported."""
    out = Scan()
    # (offset, bracket, is a guard, (line, column)) of each open bracket: its place kept from when it
    # opened, since counting the lines before it when it is reported re-read the file per broken line
    stack: list[tuple[int, str, bool, tuple[int, int]]] = []
    guards_open = 0  # how many entries of the stack are guards (Python inside: any depth)
    line_no = 1
    line_start = 0
    stmt_indent = 0
    continued = False  # the previous line ended with a backslash
    deep_reported = False
    pos = 0
    n = len(text)

    def where(offset: int) -> tuple[int, int]:
        return line_no, offset - line_start + 1

    def at_line_start() -> int:
        """Statement bookkeeping at the start of a line; returns where scanning goes on."""
        nonlocal stmt_indent, deep_reported, guards_open
        end = text.find("\n", line_start)
        end = n if end < 0 else end
        body = text[line_start:end]
        stripped = body.lstrip(" \t\f")
        if not stripped or stripped[0] in "#\r":
            return line_start
        indent = len(body) - len(stripped)
        if stack and not continued and indent <= stmt_indent and _STMT_START.match(stripped):
            _, bracket, is_guard, (line, col) = stack[0]
            out.problems.append(Problem("guard" if is_guard else "bracket", line, col, bracket))
            stack.clear()
            guards_open = 0
        if stack or continued:
            return line_start
        stmt_indent = indent
        deep_reported = False
        head = _BLOCK_HEAD.match(stripped)
        if head is not None and head.end() < len(stripped):
            start = line_start + indent + head.end()
            colon = _python_end(text, start, end, 0, True)
            if colon is not None and text[start:colon].strip():
                out.conditions[start] = colon
                return colon
        return line_start

    pos = at_line_start()
    while True:
        m = _EVENT.search(text, pos)
        if m is None:
            break
        i = m.start()
        ch = text[i]
        if ch == "\n":
            line_no += 1
            line_start = i + 1
            continued = False
            pos = at_line_start()
            continue
        if ch in "\"'":
            quote, end = _string_at(text, i)
            if end is None:
                line, col = where(i)
                out.problems.append(Problem("string", line, col, quote))
                stack.clear()  # the statement is broken: its brackets say nothing more
                guards_open = 0
                if len(quote) == 3:
                    break  # the rest of the file is inside the string
                nl = text.find("\n", i)
                pos = n if nl < 0 else nl
                continue
            newlines = text.count("\n", i, end)
            if newlines:
                line_no += newlines
                line_start = text.rfind("\n", i, end) + 1
            pos = end
            continue
        if ch == "#":
            nl = text.find("\n", i)
            pos = n if nl < 0 else nl
            continue
        if ch == "\\":
            if _CONTINUATION.match(text, i):
                continued = True
                nl = text.find("\n", i)
                line_no += 1
                line_start = nl + 1
                pos = at_line_start()
                continue
            pos = i + 1
            continue
        pos = i + 1
        if ch in _OPEN:
            if ch == "{" and not guards_open:
                continue  # not .pfa: the grammar says so in its own words
            is_guard = ch == "(" and _GUARD_HEAD.match(text, i) is not None
            stack.append((i, ch, is_guard, where(i)))
            if is_guard:
                guards_open += 1
            elif not guards_open and len(stack) > MAX_NESTING and not deep_reported:
                line, col = where(i)
                out.problems.append(Problem("depth", line, col, ch))
                deep_reported = True
            continue
        # a closing bracket
        if ch == "}" and not guards_open:
            continue
        if stack and stack[-1][1] == _CLOSE[ch]:
            offset, _, is_guard, _ = stack.pop()
            if is_guard:
                guards_open -= 1
                if not guards_open:
                    out.guards[offset] = i + 1
    return out


def mask(text: str, found: Scan) -> str:
    """``text`` with each guard and condition replaced by placeholder characters of the same length.

    Newlines are kept, so every line and column outside them stays where it was.
    """
    if not found.guards and not found.conditions:
        return text
    parts = []
    last = 0
    for start in sorted(list(found.guards) + list(found.conditions)):
        if start < last:
            continue  # a guard inside a condition: the condition covers it
        if start in found.guards:
            end = found.guards[start]
            inner = re.sub(r"[^\n]", GUARD_FILL, text[start + 1 : end - 1])
            parts.append(text[last:start] + GUARD_OPEN + inner + GUARD_CLOSE)
        else:
            end = found.conditions[start]
            parts.append(text[last:start] + COND_FILL * (end - start))
        last = end
    parts.append(text[last:])
    return "".join(parts)
