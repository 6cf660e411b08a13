"""Words for the parser's messages: terminals as a user says them, and known slips.

The table :data:`TERMINAL_WORDS` turns Lark's terminal names into words;
:func:`describe_unexpected` picks the message and hint for a syntax error.
The known mistakes are also test data: ``tests/data/pfa/mistakes.txt``
holds one malformed snippet per message.
"""

from __future__ import annotations

import re

__all__ = ["TERMINAL_WORDS", "words_for", "describe_unexpected", "describe_character"]

#: Lark terminal names -> what a user calls them.
TERMINAL_WORDS: dict[str, str] = {
    "NAME": "a name",
    "STRING": "a string",
    "NUMBER": "a number",
    "LAMBDA": "a guard `(lambda: ...)`",
    "PYCOND": "a condition",
    "SIGN": "`+` or `-`",
    "STAR": "`*`",
    "_NL": "the end of the line",
    "_INDENT": "an indented line",
    "_DEDENT": "a line with less indentation",
    "$END": "the end of the file",
    "PROFETA": "`PROFETA`",
}

# Order in which expected items are listed (the most helpful first).
_ORDER = ["RSHIFT", "SLASH", "LSQB", "RSQB", "COMMA", "RPAR", "LPAR", "AMPERSAND"]


def words_for(name: str, literal: str | None) -> str:
    """The words for terminal ``name``; ``literal`` is its text when it is a fixed string."""
    if name in TERMINAL_WORDS:
        return TERMINAL_WORDS[name]
    if literal is not None:
        return f"`{literal}`"
    return name.lower().strip("_")


def _join(words: list[str]) -> str:
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + " or " + words[-1]


def _shown(token_type: str, value: str) -> str:
    if token_type == "$END":
        return "the end of the file"
    if token_type == "_NL":
        return "the end of the line"
    if token_type in ("_INDENT", "_DEDENT"):
        return "a change of indentation"
    text = value if len(value) <= 30 else value[:27] + "..."
    return f"`{text}`"


def describe_unexpected(
    expected: set[str], token_type: str, value: str, literals: dict[str, str], context: str = ""
) -> tuple[str, str | None]:
    """Message and hint for an unexpected token.

    Args:
        expected: terminal names the parser would have accepted.
        token_type: the terminal it got.
        value: the token's text.
        literals: terminal name -> fixed text, for string terminals.
        context: the text of the line before the token (for hints).
    """
    got = _shown(token_type, value)
    exp = set(expected)
    hint = None
    before = context.rstrip()

    if "RSHIFT" in exp and "SLASH" in exp:
        msg = f"expected `>>` or `/` after the trigger, found {got}"
        if token_type == "LSQB":
            hint = "a plan is `trigger >> [ body ]`: add `>>` before `[`"
        elif token_type == "_NL":
            hint = "a plan needs a body: `trigger >> [ ... ]`; an initial belief is written `believe b(...)`"
        elif token_type == "NAME" and value == "and":
            hint = "a context joins its conditions with `&`, after `/`"
        return msg, hint
    if "RSHIFT" in exp and "AMPERSAND" in exp:
        msg = f"expected `>>` or `&` after the context condition, found {got}"
        if token_type == "LSQB":
            hint = "add `>>` between the context and the body"
        elif token_type == "NAME" and value == "and":
            hint = "conditions are joined with `&`, not `and`"
        elif token_type == "LPAR" or token_type == "NAME":
            hint = "conditions are joined with `&`"
        return msg, hint
    if exp >= {"LSQB", "NAME"} and before.endswith(">>"):
        msg = f"expected `[` to start the plan's body after `>>`, found {got}"
        if token_type in ("_NL", "$END"):
            hint = "write the body in brackets: `>> [ action(), +belief() ]`; use `>> []` for nothing"
        return msg, hint
    if "RSQB" in exp and "COMMA" in exp:
        msg = f"expected `,` or `]` in the list, found {got}"
        if token_type in ("_NL", "$END", "_DEDENT"):
            hint = "is a `]` missing at the end of the body?"
        elif token_type in ("NAME", "SIGN", "STRING"):
            hint = "separate the items with `,` (or is a `]` missing on an earlier line?)"
        return msg, hint
    if "RPAR" in exp and "COMMA" in exp:
        msg = f"expected `,` or `)` in the arguments, found {got}"
        if token_type in ("_NL", "$END"):
            hint = "is a `)` missing?"
        elif token_type == "NAME" or token_type == "STRING":
            hint = "separate the arguments with `,`"
        return msg, hint
    if exp == {"STRING"} and token_type == "NAME":
        return f"expected a string, found {got}", f'stage names are strings: write "{value}" in quotes'
    if "LPAR" in exp and token_type in ("_NL", "COMMA", "RSQB", "$END") and re.search(r"[A-Za-z0-9_]$", before):
        name = re.search(r"[A-Za-z_][A-Za-z0-9_]*$", before)
        what = name.group(0) if name else "name"
        return (
            f"expected `(` after `{what}`",
            f"beliefs, goals and actions are always called: write `{what}()`",
        )
    if token_type == "NUMBER" and "NUMBER" not in exp and before.endswith("/") is False and "/" in literals.values():
        pass
    if exp == {"NUMBER"} and token_type in ("_NL", "COMMA"):
        return "expected the arity (a number) after `/`", "write `name/N`, N being the number of arguments"
    if token_type == "_INDENT":
        return "unexpected indentation", "only the lines inside `def` and `if` blocks are indented"
    if token_type == "NAME" and value in ("lambda",):
        return "a guard must be in brackets", "write `(lambda: <condition>)`"
    if token_type == "NAME" and "LPAR" not in exp and "COLON" in exp:
        pass

    names = sorted(exp, key=lambda n: (_ORDER.index(n) if n in _ORDER else len(_ORDER), n))
    words = []
    for n in names:
        w = words_for(n, literals.get(n))
        if w not in words:
            words.append(w)
    if len(words) > 6:
        words = words[:6] + ["..."]
        msg = f"unexpected {got}"
    else:
        msg = f"expected {_join(words)}, found {got}" if words else f"unexpected {got}"
    return msg, hint


def describe_character(char: str, context: str, rest: str) -> tuple[str, str | None]:
    """Message and hint for a character that starts no token."""
    shown = {"\n": "end of line"}.get(char, char)
    msg = f"unexpected character `{shown}`"
    hint = None
    if char in "\"'":
        msg = "this string is never closed"
        hint = f"add the closing {char} on the same line (or use triple quotes for several lines)"
    elif char == "=" and re.search(r"lambda\s*:", context):
        hint = "a guard compares with `==`"
    elif char == ":" and re.search(r"\(\s*lambda\s*$", context):
        hint = "the guard's brackets do not balance: write `(lambda: <condition>)`"
    elif char == ":" :
        hint = "a guard is written `(lambda: <condition>)`; blocks (`def`, `if`) end their line with `:`"
    elif char == "!":
        hint = "goals are written without `!`: `g(...)` achieves g, `-g(...)` drops it"
    elif char == ";":
        hint = "put each plan on its own line; items of a body are separated by `,`"
    elif char == "{":
        hint = "a body is written in square brackets: `>> [ ... ]`"
    elif char == "=":
        hint = "constants are written `const NAME = value`; a guard compares with `==`"
    elif char == ".":
        hint = "dotted names are not allowed in plans; import the action or belief by name"
    elif char == "?":
        hint = None
    return msg, hint
