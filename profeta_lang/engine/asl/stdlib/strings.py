"""Jason's string actions: ``.substring .lower_case .upper_case .replace .term2string``.

Where Jason takes "a string" it also takes any term, as its text
(``toString``): ``.substring(a(10), b(t1,a(10)), P)`` finds ``a(10)`` at 5.
``.replace`` and ``.delete`` of strings take Java's regular expressions
(``String.replaceAll``); the common ones mean the same in Python's ``re``,
and a replacement's ``$1`` is a group as in Java.
"""

from __future__ import annotations

import re
from typing import Any, Callable, Iterator

from ..terms import Struct, Var, to_text
from ..unify import unify
from .registry import AslActionError, internal, one, resolved, wrong

__all__ = ["plain", "plain_text", "java_replace_all"]


def plain(t: Any) -> str:
    """A term as Jason's actions read it as text: a string's own characters, else ``toString``.

    (``.concat``'s ``getPlainValue`` also drops a quoted atom's quotes.)
    """
    if type(t) is str:
        return t
    text = to_text(t)
    if type(t) is Struct and len(text) > 1 and text[0] == "'" and text[-1] == "'":
        return text[1:-1]
    return text


def java_replace_all(text: str, regex: str, replacement: str) -> str:
    """Java's ``text.replaceAll(regex, replacement)``: ``$n``/``${name}`` are groups, ``\\c`` is ``c``."""
    try:
        pattern = re.compile(regex)
    except re.error as e:
        raise AslActionError(f"invalid regular expression '{regex}': {e}") from None
    return pattern.sub(_java_replacement(replacement), text)


def _java_replacement(template: str) -> Callable[[re.Match], str]:
    parts: list = []  # strings, and ints or names for groups
    i, n = 0, len(template)
    literal = []
    while i < n:
        c = template[i]
        if c == "\\" and i + 1 < n:
            literal.append(template[i + 1])
            i += 2
        elif c == "$" and i + 1 < n and template[i + 1] == "{":
            end = template.find("}", i)
            if end < 0:
                raise AslActionError(f"named capturing group is missing trailing '}}' in '{template}'")
            parts.append("".join(literal))
            literal = []
            parts.append(template[i + 2:end])
            i = end + 1
        elif c == "$" and i + 1 < n and template[i + 1].isdigit():
            j = i + 1
            while j < n and template[j].isdigit():
                j += 1
            parts.append("".join(literal))
            literal = []
            parts.append(int(template[i + 1:j]))
            i = j
        else:
            literal.append(c)
            i += 1
    parts.append("".join(literal))

    def expand(m: re.Match) -> str:
        out = []
        for k, p in enumerate(parts):
            if k % 2 == 0:
                out.append(p)
            else:
                out.append(_group(m, p))
        return "".join(out)

    return expand


def _group(m: re.Match, ref: int | str) -> str:
    if type(ref) is int:
        # Java reads as many digits as still name a group ($12 with one group is $1 then "2").
        digits = str(ref)
        while len(digits) > 1 and int(digits) > m.re.groups:
            digits = digits[:-1]
        rest = str(ref)[len(digits):]
        index = int(digits)
        if index > m.re.groups:
            raise AslActionError(f"No group {index}")
        return (m.group(index) or "") + rest
    try:
        return m.group(ref) or ""
    except IndexError:
        raise AslActionError(f"No group with name {{{ref}}}") from None


# ---------------------------------------------------------------- .substring


@internal(".substring", arity=(2, 4))
def substring(args: tuple, env: dict, ctx: Any) -> Any:
    """``.substring(S, Str)``: S occurs in Str; ``.substring(S, Str, P[, E])``: at position P, ending at E.

    With S unbound and P a number: S is Str from P (to E, exclusive). Else it
    backtracks over every P where S occurs, E the index of its last character
    (as Jason's ``substring.java`` counts it).
    """
    a = resolved(args, env)
    s0, s1 = plain_text(a[0]), plain_text(a[1])
    if len(a) == 2:
        return (env,) if s0 in s1 else ()
    start_given = type(a[2]) in (int, float)
    if start_given and type(a[0]) is Var:
        return one(a[0], _cut(s1, a), env)
    if start_given and type(a[1]) is Var:
        # Jason keeps this reading (S's slice into Str) "for compatibility reasons".
        return one(a[1], _cut(s0, a), env)
    return _positions(s0, s1, a, env)


def _cut(s: str, a: tuple) -> str:
    start = int(a[2])
    end = int(a[3]) if len(a) == 4 and type(a[3]) in (int, float) else len(s)
    if not 0 <= start <= end <= len(s):
        raise AslActionError(f"begin {start}, end {end}, length {len(s)}")
    return s[start:end]


def _positions(s0: str, s1: str, a: tuple, env: dict) -> Iterator[dict]:
    pos = 0
    while pos < len(s1):
        pos = s1.find(s0, pos)
        if pos < 0:
            return
        e = unify(a[2], pos, env)
        if e is not None and len(a) == 4:
            e = unify(a[3], pos + len(s0) - 1, e)
        pos += 1
        if e is not None:
            yield e


# ---------------------------------------------------------------- case, replace


@internal(".lower_case", arity=2)
def lower_case(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.lower_case(S, L)``: L is the string S (or its text) in lower case."""
    s, out = resolved(args, env)
    return one(plain_text(s).lower(), out, env)


@internal(".upper_case", arity=2)
def upper_case(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.upper_case(S, U)``: U is the string S (or its text) in upper case."""
    s, out = resolved(args, env)
    return one(plain_text(s).upper(), out, env)


def plain_text(t: Any) -> str:
    """A string's characters, or any other term's ``toString`` (quotes of a quoted atom kept, as Jason does here)."""
    return t if type(t) is str else to_text(t)


@internal(".replace", arity=4)
def replace(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.replace(S, Regex, With, R)``: R is S with every match of the regular expression replaced."""
    s, regex, repl, out = resolved(args, env)
    if type(regex) is not str or type(repl) is not str:
        raise wrong(".replace", "the second and third arguments must be strings")
    return one(java_replace_all(plain_text(s), regex, repl), out, env)


# ---------------------------------------------------------------- .term2string


@internal(".term2string", arity=2)
def term2string(args: tuple, env: dict, ctx: Any) -> tuple:
    """``.term2string(T, S)``: S is T's text; with T unbound, T is S read as a term (an atom if it is none).

    Reading a term needs the ``.asl`` parser: the agent gives it as
    ``ctx.parse_term(text) -> term`` (raising on text that is no term).
    """
    t, s = resolved(args, env)
    if type(t) is not Var and type(s) is str:
        return (env,) if to_text(t) == s else ()
    if type(t) is not Var and type(s) is Var:
        return one(to_text(t), s, env)
    if type(t) is Var:
        text = s if type(s) is str else to_text(s)
        parse = getattr(ctx, "parse_term", None)
        if parse is None:
            raise AslActionError(".term2string cannot read a term from a string here: the agent gives no parser")
        try:
            term = parse(text)
        except Exception:  # any text the parser refuses is, as in Jason, an atom of that text
            term = Struct(text)
        return one(t, term, env)
    raise AslActionError("invalid case of term2string")
