"""``profeta check`` for ``.asl`` files: Jason's syntax errors, unknown internal actions, singleton variables.

* what :func:`~profeta_lang.asl.parse_file` finds (``file:line:col``, in words);
* an internal action no library has (``.prnt``), in a plan or in a rule: an
  error, with the closest known name ("did you mean `.print`?");
* a variable that occurs once in a plan or a rule and is not ``_`` or
  ``_Name``: a warning, as Jason's parser gives (it is usually a typo).
"""

from __future__ import annotations

import difflib
from typing import Any, Iterable

from ..core.errors import Diagnostic, Severity
from ..engine.asl.actions import CONTEXT, STEP
from ..engine.asl.stdlib import FUNCTIONS, REGISTRY
from ..engine.asl.terms import AnnotVar, Arith, Formula, Partial, PlanTerm, Struct, Var
from . import parse_file, parse_text

__all__ = ["check_asl", "known_internal_actions"]


def known_internal_actions() -> set[str]:
    """Every internal action an ``.asl`` agent can call."""
    from ..engine.asl import goals, meta  # noqa: F401  (they register into STEP and CONTEXT)

    return set(STEP) | set(CONTEXT) | set(REGISTRY) | {".if_then_else", ".loop", ".foreach"}


def check_asl(path: str, source_path: Iterable[str] = (), text: str | None = None) -> list[Diagnostic]:
    """The findings of one ``.asl`` file (and what it includes); ``text``: its content, when not the file's (an editor's)."""
    result = parse_file(path, source_path) if text is None else parse_text(text, path, source_path)
    found = list(result.diagnostics)
    if result.program is None:
        return found
    known = known_internal_actions()
    more: list[Diagnostic] = []
    for plan in result.program.plans:
        more.extend(_internal_actions((plan.context, plan.body), plan.span, known))
        more.extend(_singletons(plan, plan.span))
    for rule in result.program.rules:
        more.extend(_internal_actions(rule.body, rule.span, known))  # (Jason's search demo calls them in rules)
        more.extend(_singletons(rule, rule.span))
    files: dict[str, int] = {}
    for d in more:  # in the order of the source: a file as first met, then line and column
        if d.span is not None:
            files.setdefault(d.span.file, len(files))
    more.sort(key=lambda d: (files[d.span.file], d.span.line, d.span.column) if d.span is not None else (-1, 0, 0))
    return found + more


def _walk(node: Any) -> Iterable[Any]:
    """Every term and step inside a program node (plans, bodies, terms), depth first."""
    stack = [node]
    while stack:
        x = stack.pop()
        yield x
        t = type(x)
        if t is tuple:
            stack.extend(reversed(x))
        elif t is Struct:
            stack.extend(reversed(x.args))
            if type(x.annots) is tuple:
                stack.extend(x.annots)
            elif x.annots:
                stack.append(x.annots)
        elif t is Partial:
            stack.extend(x.items)
            stack.append(x.tail)
        elif t in (Arith, Formula):
            stack.extend(reversed(x.args))
        elif t is AnnotVar:
            stack.append(x.var)
            stack.append(x.annots)
        elif t is PlanTerm:
            stack.append(x.value)
        elif hasattr(x, "__dataclass_fields__"):
            for name in x.__dataclass_fields__:
                if name not in ("span", "source"):
                    stack.append(getattr(x, name))


def _internal_actions(node: Any, where: Any, known: set[str]) -> list[Diagnostic]:
    """The unknown internal actions in ``node`` (a plan's context and body, a rule's body); ``where``: its span."""
    out = []
    spans: dict[int, Any] = {}
    for x in _walk(node):
        span = getattr(x, "span", None)
        if span is not None:
            for y in _walk(getattr(x, "term", None) or getattr(x, "formula", None) or ()):
                spans.setdefault(id(y), span)
        if type(x) is Struct and x.functor.startswith(".") and x.functor not in known and x.functor not in FUNCTIONS:
            close = difflib.get_close_matches(x.functor, sorted(known), n=1, cutoff=0.6)
            out.append(Diagnostic(Severity.ERROR, f"unknown internal action {x.functor}", spans.get(id(x), where),
                                  f"did you mean `{close[0]}`?" if close else "see docs/jason.md for those that run",
                                  "unknown-internal-action"))
    return out


def _singletons(node: Any, span: Any) -> list[Diagnostic]:
    counts: dict[Var, int] = {}
    for x in _walk(node):
        if type(x) is Var:
            counts[x] = counts.get(x, 0) + 1
    out = []
    for var, n in counts.items():
        if n == 1 and not var.name.startswith("_"):
            out.append(Diagnostic(Severity.WARNING, f"the variable {var.name} occurs only once", span,
                                  f"write _ or _{var.name} when any value will do (a typo, otherwise)", "singleton"))
    return out
