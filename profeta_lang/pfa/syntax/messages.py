"""Words for the parser's messages: terminals as a user says them, and known slips.

The table :data:`TERMINAL_WORDS` turns Lark's terminal names into words;
:func:`describe_unexpected` picks the message and hint for a syntax error.
The known mistakes are also test data: ``tests/data/pfa/mistakes.txt``
holds one malformed snippet per message.
"""

from __future__ import annotations

import re

__all__ = [
    "TERMINAL_WORDS",
    "LINE_KEYWORDS",
    "words_for",
    "describe_unexpected",
    "describe_character",
    "misspelled_keyword",
    "string_prefix",
]

#: The words that start a line of their own kind (a misspelling of one is offered the word).
LINE_KEYWORDS = (
    "belief singleton reactor goal action import from include sensor believe achieve const option accept def "
    "if elif else pass ros2 rule"
).split()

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
_ORDER = [">>", "/", "[", "]", ",", ")", "(", "&"]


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


def _printable(text: str) -> str:
    """``text`` with control characters written as escapes (``\\x04``), so that a message shows them."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def _shown(token_type: str, value: str) -> str:
    if token_type == "$END":
        return "the end of the file"
    if token_type == "_NL":
        return "the end of the line"
    if token_type in ("_INDENT", "_DEDENT"):
        return "a change of indentation"
    text = " ".join(value.split()) if "\n" in value else value  # a guard over several lines, on one
    text = _printable(text if len(text) <= 30 else text[:27] + "...")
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
    # Speak of fixed tokens by their text: {">>", "/", "_NL", "NAME", ...}.
    exp = {literals.get(n, n) for n in expected}
    tok = literals.get(token_type, token_type)
    hint = None
    before = context.rstrip()

    if re.search(r"(?:^|[/&|(]|:-)\s*not$", before) and "(" in exp:
        return (
            f"expected a condition after `not`, found {got}",
            "`not` negates the condition after it: `not b(...)`, or several in brackets, `not (b(...) & c(...))`",
        )
    if tok in ("|", "&") and before.endswith(tok) and "(" in exp:
        return (
            f"expected a condition after `{tok}`, found {got}",
            f"`{tok}{tok}` is not .pfa: a context joins its conditions with one `&` (and) or one `|` (or)",
        )
    if exp == {":-"}:
        return (
            f"expected `:-` after the rule's head, found {got}",
            "a rule is `rule head(\"A\", ...) :- conditions`, its body a context as after a plan's `/`",
        )
    if "(" in exp and "not" in exp and tok in ("_NL", "$END") and before.rstrip().endswith(":-"):
        return (
            f"expected the rule's body after `:-`, found {got}",
            "a rule's body is a context, as after a plan's `/`: `rule r(\"A\") :- b(\"A\") & not c(\"A\")`",
        )
    if tok == ">>" and "_NL" in exp and re.match(r"\s*rule\b", context):
        return (
            f"expected the end of the line, found {got}",
            "a rule has no body of steps: `rule head(...) :- conditions`; a plan is `trigger / context >> [ ... ]`",
        )
    if tok == ":" and re.search(r"lambda\s*$", before):
        if not re.search(r"\(\s*lambda\s*$", before):
            return "a guard must be in brackets", "write `(lambda: <condition>)`"
        return (
            "the brackets of this guard do not balance",
            "write the guard as `(lambda: <condition>)`, with as many `)` as `(`",
        )
    if re.search(r"\blambda\s*$", before) and tok == "NAME":
        return "a guard takes no parameters", "write `(lambda: <condition>)`: it sees the plan's variables by name"
    if tok == "=" and "," in exp and ")" in exp:
        return (
            f"expected `,` or `)` in the arguments, found {got}",
            "arguments are positional, as in the paper: `b(1, 2)`; a variable is a quoted name, `\"X\"`",
        )
    if ">>" in exp and "/" in exp:
        msg = f"expected `>>` or `/` after the trigger, found {got}"
        if tok == "[":
            hint = "a plan is `trigger >> [ body ]`: add `>>` before `[`"
        elif tok == "_NL":
            hint = "a plan needs a body: `trigger >> [ ... ]`; an initial belief is written `believe b(...)`"
        elif tok == "NAME" and value in ("and", "or", "not"):
            hint = "a context starts with `/`; the paper joins its conditions with `&`"
        elif tok in (">", "="):
            hint = "the body comes after `>>` (two `>`)"
        elif tok == ",":
            hint = "a context starts with `/`; its conditions are joined with `&`"
        return msg, hint
    if ">>" in exp and "&" in exp:
        msg = f"expected `>>`, `&` or `|` after the context condition, found {got}"
        if tok == "[":
            hint = "add `>>` between the context and the body"
        elif tok == "NAME" and value in ("and", "or"):
            hint = (
                "`and` and `or` are Python: the paper joins conditions with `&`, not `and` (`b(...) & c(...)`); "
                "`|` is or (`b(...) | c(...)`)"
            )
        elif tok in ("(", "NAME", "LAMBDA", ","):
            hint = "conditions are joined with `&` (and) or `|` (or)"
        return msg, hint
    if {"[", "NAME"} <= exp and before.endswith(">>"):
        msg = f"expected `[` to start the plan's body after `>>`, found {got}"
        if tok in ("_NL", "$END"):
            hint = "write the body in brackets: `>> [ action(), +belief() ]`; use `>> []` for nothing"
        elif tok == "(":
            hint = "a body is written in square brackets: `>> [ ... ]`"
        return msg, hint
    if "]" in exp and "," in exp:
        msg = f"expected `,` or `]` in the list, found {got}"
        if tok in ("_NL", "$END", "_DEDENT"):
            hint = "is a `]` missing at the end of the body?"
        elif tok in ("NAME", "SIGN", "STRING"):
            hint = "separate the items with `,` (or is a `]` missing on an earlier line?)"
        elif tok == ">>":
            hint = "is a `]` missing before `>>`?"
        return msg, hint
    if ")" in exp and "," in exp:
        msg = f"expected `,` or `)` in the arguments, found {got}"
        if tok in ("_NL", "$END"):
            hint = "is a `)` missing?"
        elif tok in ("NAME", "STRING", "NUMBER"):
            hint = "separate the arguments with `,`"
        elif tok in (">>", "/", "]"):
            hint = "is a `)` missing before it?"
        return msg, hint
    if ")" in exp and tok in (">>", "/", "]", "_NL", "$END", "&"):
        return f"expected `)` to close the arguments, found {got}", "is a `)` missing?"
    if exp == {"STRING"} and tok == "NAME":
        return f"expected a string, found {got}", f'stage names are strings: write "{value}" in quotes'
    if "(" in exp and tok in ("_NL", ",", "]", "$END", ">>", "/") and re.search(r"[A-Za-z0-9_]$", before):
        name = re.search(r"[A-Za-z_][A-Za-z0-9_]*$", before)
        what = name.group(0) if name else "name"
        return (
            f"expected `(` after `{what}`",
            f"beliefs, goals and actions are always called: write `{what}()`",
        )
    if exp == {"NUMBER"}:
        return f"expected the number of arguments after `/`, found {got}", "write `name/N`, for example `pose/3`"
    if "_NL" in exp and tok in ("NAME", "SIGN", ","):
        msg = f"expected the end of the line, found {got}"
        hint = "put each plan on its own line (plans are not separated by `,`)"
        if tok == "NAME" and before.rstrip().endswith(")") and not before.rstrip().endswith("])"):
            hint = "put each plan on its own line"
        return msg, hint
    if tok == "_INDENT":
        return "unexpected indentation", "only the lines inside `def` and `if` blocks are indented"
    if tok == "NAME" and value == "lambda":
        return "a guard must be in brackets", "write `(lambda: <condition>)`"
    if tok == "_NL" and ":" in exp:
        return "expected `:` at the end of this line", "`def`, `if`, `elif` and `else` lines end with `:`"
    if tok == "=" and "=" not in exp:
        hint = "constants are written `const NAME = value`; a guard compares with `==`"

    names = sorted(exp, key=lambda n: (_ORDER.index(n) if n in _ORDER else len(_ORDER), n))
    words = []
    for n in names:
        w = TERMINAL_WORDS.get(n) or (f"`{n}`" if n not in expected else words_for(n, None))
        if w not in words:
            words.append(w)
    if len(words) > 6 or not words:
        msg = f"unexpected {got}"
    else:
        msg = f"expected {_join(words)}, found {got}"
    return msg, hint


def describe_character(char: str, context: str, rest: str) -> tuple[str, str | None]:
    """Message and hint for a character that starts no token."""
    shown = {"\n": "end of line"}.get(char) or _printable(char)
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
    elif char == ">":
        hint = "the body comes after `>>` (two `>`)"
    elif char in "!~" and re.search(r"(?:[/&|(]|:-|\bnot)\s*$", context):
        hint = "negation in a context is written `not`: `not b(...)`" + (
            " (`~` is the Python DSL's)" if char == "~" else "")
    elif char == "\\" and rest[1:2] == "+":
        hint = "negation in a context is written `not`: `not b(...)`, not Prolog's `\\+`"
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


def misspelled_keyword(before: str) -> tuple[str, str] | None:
    """(word, keyword) when ``before`` is one word that is a near miss of a line keyword (``beleif``)."""
    m = re.fullmatch(r"[ \t]*([A-Za-z_][A-Za-z0-9_]*)[ \t]+", before)
    if m is None or m.group(1) in LINE_KEYWORDS:
        return None
    import difflib

    close = difflib.get_close_matches(m.group(1), LINE_KEYWORDS, n=1, cutoff=0.7)
    return (m.group(1), close[0]) if close else None


_PREFIX = re.compile(r"(?:^|(?<=[^A-Za-z0-9_]))([rRbBuUfF]|[rR][bBfF]|[bBfF][rR])$")


def string_prefix(before: str) -> str | None:
    """The string prefix (``r``, ``f``, ``rb``...) right before a string, or None."""
    m = _PREFIX.search(before)
    return m.group(1) if m else None


#: What to say about a string prefix, which .pfa strings do not take.
PREFIX_HINT = (
    "a .pfa string is a plain Python literal in single, double or triple quotes, with backslash escapes "
    "(write `\\\\` for one backslash); raw and f-strings work inside guards and statements"
)
