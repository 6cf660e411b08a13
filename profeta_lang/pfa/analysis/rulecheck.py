"""The checks of rules (R27): each variable of a rule's head bound by its body, its body's variables as a plan's.

A rule may be queried with any of its head's arguments unbound, so its body
must bind every one of them (a query would get no value otherwise), and it
starts with nothing bound: a guard or a ``not`` that reads a head variable
must come after a condition that binds it. The rest is what
:mod:`.variables` checks in a plan's context (a ``not`` of an unbound
variable, one only some alternatives of an ``|`` bind, one bound and never
used). A constant in a head, a name that is not a rule's and arities are the
compiler's (:mod:`..compile.rules`); a rule nothing uses is a name nothing
uses (:func:`.index.unused_names`).
"""

from __future__ import annotations

from ...core import ir
from .findings import err
from .variables import Vars, atom_vars, check_conditions, warn_unused

__all__ = ["check_rules"]

_GUARD_HINT = 'bind "{name}" in a belief or rule query earlier in the body: a rule\'s head binds nothing by itself'


def check_rules(rules: tuple[ir.Rule, ...], arg_spans: dict, out: list) -> None:
    """Every finding on ``rules`` (compiled ones: their heads hold variables only)."""
    for rule in rules:
        v = Vars()
        check_conditions(v, rule.body, rule.namespace, arg_spans, set(), out, _GUARD_HINT)
        for name, span in atom_vars(rule.head, arg_spans):
            v.see(name, span)
            if name in v.bound:
                continue
            where = v.partial.get(name)
            err(
                out,
                f'the head\'s variable "{name}" is bound by nothing in the rule\'s body: a query with it unbound '
                "would get no value",
                span,
                (f"only some alternatives of the `|`{' at ' + str(where) if where else ''} bind it; "
                 if name in v.partial else "")
                + f'bind "{name}" in the body with a belief or rule query (a guard or a `not` binds nothing)',
                "rule-head",
            )
            v.errored.add(name)
        warn_unused(v, out)
