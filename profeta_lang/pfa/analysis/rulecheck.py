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

A rule name none of whose rules can hold (each needs, in every way through
its body, a rule that cannot hold either: ``rule loop("A") :- loop("A")``,
no base case) is a warning at its first rule: a query of it never has a
solution; it fails, or goes on until the search's depth bound (R27).
"""

from __future__ import annotations

from ...core import ir
from .findings import err, warn
from .variables import Vars, atom_vars, check_conditions, warn_unused

__all__ = ["check_rules"]

_GUARD_HINT = 'bind "{name}" in a belief or rule query earlier in the body: a rule\'s head binds nothing by itself'


def check_rules(rules: tuple[ir.Rule, ...], arg_spans: dict, out: list, beliefs: frozenset = frozenset()) -> None:
    """Every finding on ``rules`` (compiled ones: their heads hold variables only).

    ``beliefs``: the names also declared as beliefs, whose KB entries end a
    query whatever their rules do.
    """
    _check_base_cases(rules, beliefs, out)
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


def _key(atom: ir.Atom) -> tuple[str, int]:
    return atom.name, len(atom.args)


def _can_end(items: tuple, ends: set) -> bool:
    """Whether the conjunction ``items`` has a way through that needs only rules that can hold.

    (A ``not`` needs nothing to hold: it holds when what it negates fails.)
    """
    for item in items:
        kind = type(item)
        if kind is ir.RuleQuery and _key(item.atom) not in ends:
            return False
        if kind is ir.Or and not any(_can_end(alt, ends) for alt in item.alternatives):
            return False
    return True


def _check_base_cases(rules: tuple[ir.Rule, ...], beliefs: frozenset, out: list) -> None:
    """Warn at the first rule of each name whose every rule needs, through its body, one that cannot hold."""
    first: dict[tuple[str, int], ir.Rule] = {}
    for rule in rules:
        first.setdefault(_key(rule.head), rule)
    # The least fixed point: a name can hold when it is a belief too, or one of its rules' bodies can.
    ends = {key for key in first if key[0] in beliefs}
    changed = True
    while changed:
        changed = False
        for rule in rules:
            key = _key(rule.head)
            if key not in ends and _can_end(rule.body, ends):
                ends.add(key)
                changed = True
    for key, rule in first.items():
        if key in ends:
            continue
        warn(
            out,
            f"rule `{key[0]}/{key[1]}` can never hold: it has no base case (each of its rules needs a rule "
            "that cannot hold either), so a query of it fails, or goes on until the search's depth bound",
            rule.span,
            "add a base case, a rule of the same name whose body does not call it (written first)",
            "no-base-case",
        )
