"""Rules, ``not`` and ``|`` in contexts (R26, R27): their solutions, found over the KB.

A plan's generated ``applies`` (:mod:`.codegen.context`) writes belief
queries and guards out as Python; a :class:`~profeta_lang.core.ir.RuleQuery`,
a :class:`~profeta_lang.core.ir.Not` or an :class:`~profeta_lang.core.ir.Or`
it hands to :func:`solve` and :func:`holds` here, with the bindings made so
far. They find solutions as the context does (R03): depth first, left to
right, each alternative in order, every matching belief oldest first; a
rule query first yields the KB's beliefs of its name and arity, then each
rule's solutions in the order the rules were added (R27).

The search keeps its own stack of choice points (a list of generators, each
the untried alternatives of one condition) instead of recursing in Python,
so a rule may recurse as deep as :data:`MAX_RULE_DEPTH` calls, whatever
Python's recursion limit; a query that goes deeper (a rule that calls itself
without end) raises :class:`RuleDepthError`, naming the rule and its place.

A ``not`` is negation as failure: it holds when its conjunction has no
solution under the bindings made so far, and binds nothing. An ``|`` binds
the variables every alternative binds (:func:`surely_binds`); one only some
alternatives bind stays inside them. Rules raise no events: solving only
reads the KB.
"""

from __future__ import annotations

from typing import Any, Iterator

from ..core import ir
from ..core.errors import ProfetaRuntimeError, SemanticError
from ..core.ir import BeliefQuery, Guard, Not, Or, RuleQuery
from ..core.kb import KnowledgeBase
from ..core.terms import Var, format_term

__all__ = ["MAX_RULE_DEPTH", "RuleDepthError", "solve", "holds", "surely_binds", "check_rule", "uses_logic", "queried"]

#: How many rule calls deep a query may go (each call a rule's head entered, until its body is solved).
MAX_RULE_DEPTH = 10_000


class RuleDepthError(ProfetaRuntimeError):
    """A rule query went :data:`MAX_RULE_DEPTH` calls deep: a rule that calls itself without end (R27)."""


# Frames of a continuation (what is left to solve), linked through their last field:
#   (_SEQ, items, i, next)          the conditions items[i:], then next
#   (_RET, call args, head, caller bindings, next)
#                                   a rule's body solved: its head's values into the caller's bindings
#   (_KEEP, bindings before, names, next)
#                                   an alternative of `|` solved: keep what it binds that every alternative binds
#   (_NOT_FOUND, mark)              a `not`'s conjunction has a solution: the `not` fails
_SEQ, _RET, _KEEP, _NOT_FOUND = range(4)
_UNBOUND = object()


class _NotMark:
    """On the stack below the search of a ``not``: reached with that search exhausted, the ``not`` holds."""

    __slots__ = ("cont", "env", "depth")

    def __init__(self, cont: Any, env: dict, depth: int):
        self.cont = cont
        self.env = env
        self.depth = depth


def _same(a: Any, b: Any) -> bool:
    try:  # Python == decides; a comparison that raises is no match (terms.match_args)
        return bool(a == b)
    except Exception:
        return False


def solve(kb: KnowledgeBase, items: tuple, env: dict) -> Iterator[dict]:
    """Each solution of the conjunction ``items`` under the bindings ``env``, in order (R03, R26, R27).

    A solution is a dict of bindings (``env`` itself when nothing was bound);
    ``env`` is never changed.
    """
    stack: list = [iter((((_SEQ, items, 0, None), env, 0),))]
    index: dict = {}  # buckets indexed by an argument, for this search (the KB does not change meanwhile)
    pop = stack.pop
    push = stack.append
    while stack:
        top = stack[-1]
        if type(top) is _NotMark:  # the search of its `not` found nothing: the `not` holds
            stack[-1] = iter(((top.cont, top.env, top.depth),))
            continue
        state = next(top, None)
        if state is None:
            pop()
            continue
        cont, env, depth = state
        while True:  # the conditions that need no choice point, in place
            if cont is None:
                yield env
                break
            tag = cont[0]
            if tag is _SEQ:
                _, conds, i, after = cont
                if i == len(conds):
                    cont = after
                    continue
                item = conds[i]
                rest = (_SEQ, conds, i + 1, after) if i + 1 < len(conds) else after
                kind = type(item)
                if kind is Guard:
                    if item.evaluate(env):
                        cont = rest
                        continue
                    break
                if kind is BeliefQuery:
                    push(_beliefs(kb, item.atom, env, rest, depth, index))
                elif kind is RuleQuery:
                    push(_rule_query(kb, item.atom, env, rest, depth, index))
                elif kind is Or:
                    push(_alternatives(item, env, rest, depth))
                elif kind is Not:
                    mark = _NotMark(rest, env, depth)
                    push(mark)
                    push(iter((((_SEQ, item.items, 0, (_NOT_FOUND, mark)), env, depth),)))
                else:
                    raise TypeError(f"not a condition of a context: {item!r}")
                break
            if tag is _RET:
                _, call, head, caller, after = cont
                env = _answer(call, head, env, caller)
                if env is None:
                    break
                cont = after
                depth -= 1
                continue
            if tag is _KEEP:
                _, before, names, after = cont
                if len(env) != len(before):
                    env = {k: v for k, v in env.items() if k in before or k in names}
                cont = after
                continue
            # _NOT_FOUND: a solution of a `not`'s conjunction; the `not` fails, its search is dropped
            mark = cont[1]
            while pop() is not mark:
                pass
            break


def holds(kb: KnowledgeBase, items: tuple, env: dict) -> bool:
    """True when the conjunction ``items`` has a solution under ``env`` (what ``not`` negates, R26)."""
    for _ in solve(kb, items, env):
        return True
    return False


def _beliefs(kb: KnowledgeBase, atom: ir.Atom, env: dict, rest: Any, depth: int, index: dict) -> Iterator[tuple]:
    """The states after a belief pattern: one per matching belief, oldest first (R03).

    ``index``: the search's buckets indexed by an argument (:func:`_indexed`).
    """
    bucket = kb._buckets.get((atom.name, len(atom.args)))
    if not bucket:
        return
    pattern = atom.args
    given = []  # each argument's value under the bindings, or _UNBOUND
    for p in pattern:
        if type(p) is Var:
            p = _UNBOUND if p.name == "_" else env.get(p.name, _UNBOUND)
        given.append(p)
    if _UNBOUND not in given:  # ground under the bindings: one probe of the bucket, no scan (as the generated code's kb.contains)
        if kb.contains(atom.name, tuple(given)):
            yield (rest, env, depth)
        return
    candidates = bucket.values()
    if len(bucket) > _INDEX_FROM:
        found = _indexed(bucket, given, index)
        if found is not None:
            candidates = found
    for args in candidates:
        out = env
        for p, v in zip(pattern, args):
            if type(p) is Var:
                if p.name == "_":
                    continue
                old = out.get(p.name, _UNBOUND)
                if old is _UNBOUND:
                    if out is env:
                        out = dict(env)
                    out[p.name] = v
                    continue
                p = old
            if not _same(p, v):
                break
        else:
            yield (rest, out, depth)


#: A bucket larger than this is indexed by its first given argument for a search that looks in it (:func:`_indexed`).
_INDEX_FROM = 8


def _indexed(bucket: dict, given: list, index: dict) -> list | None:
    """The beliefs of ``bucket`` whose first given argument has its value, oldest first; None to scan instead.

    A rule that recurses looks in the same bucket with another value at
    each call (``edge("A", "C")`` with A bound): a scan each time would make
    the search quadratic. The bucket is indexed once per search (a
    :func:`solve` call, during which the KB does not change), by argument
    position; values that cannot be hashed are scanned for.
    """
    for pos, value in enumerate(given):
        if value is not _UNBOUND:
            break
    else:
        return None
    key = (id(bucket), pos)
    table = index.get(key)
    if table is None:
        table = {}
        try:
            for args in bucket.values():
                found = table.get(args[pos])
                if found is None:
                    table[args[pos]] = [args]
                else:
                    found.append(args)
        except TypeError:  # an argument that is no key
            table = False
        index[key] = table
    if table is False:
        return None
    try:
        return table.get(value, ())
    except TypeError:
        return None


def _rule_query(kb: KnowledgeBase, atom: ir.Atom, env: dict, rest: Any, depth: int, index: dict) -> Iterator[tuple]:
    """The states after a rule query: the KB's beliefs of its name first, then each rule's body to solve (R27)."""
    yield from _beliefs(kb, atom, env, rest, depth, index)
    rules = kb.rules_of(atom.name, len(atom.args))
    if not rules:
        return
    call = []
    for a in atom.args:
        if type(a) is Var:
            call.append(_UNBOUND if a.name == "_" else env.get(a.name, _UNBOUND))
        else:
            call.append(a)
    for rule, head in rules:
        inner: dict = {}
        for name, value in zip(head, call):
            if value is _UNBOUND:
                continue
            old = inner.get(name, _UNBOUND)
            if old is _UNBOUND:
                inner[name] = value
            elif not _same(old, value):
                break
        else:
            if depth >= MAX_RULE_DEPTH:
                raise RuleDepthError(
                    f"rule `{rule.head.name}/{len(head)}` went {MAX_RULE_DEPTH:,} calls deep: it calls itself "
                    "without end",
                    rule.span,
                    "a recursive rule needs a case that does not call it again (a base case, written first), and "
                    "data without cycles for it to go round: an edge back leads round the cycle again and again",
                    "rule-depth",
                )
            yield ((_SEQ, rule.body, 0, (_RET, atom.args, head, env, rest)), inner, depth + 1)


def _answer(call: tuple, head: tuple, inner: dict, caller: dict) -> dict | None:
    """A rule's solution as the caller's bindings: its head's values matched against the query's arguments."""
    out = caller
    for p, name in zip(call, head):
        if type(p) is not Var or p.name == "_":
            continue  # a constant was given to the rule as its head's value: it holds it still
        v = inner.get(name, _UNBOUND)
        if v is _UNBOUND:
            continue  # (a head variable the body does not bind: check_rule refuses such a rule)
        old = out.get(p.name, _UNBOUND)
        if old is _UNBOUND:
            if out is caller:
                out = dict(caller)
            out[p.name] = v
        elif not _same(old, v):
            return None
    return out


# id(Or) -> (the Or, the names every alternative binds): made once for each `|`.
_COMMON: dict[int, tuple] = {}


def _alternatives(item: Or, env: dict, rest: Any, depth: int) -> Iterator[tuple]:
    """The states of an ``|``: each alternative in order, then what every alternative binds kept (R26)."""
    found = _COMMON.get(id(item))
    if found is None or found[0] is not item:
        if len(_COMMON) > 10_000:
            _COMMON.clear()
        found = _COMMON[id(item)] = (item, frozenset(surely_binds((item,))))
    keep = (_KEEP, env, found[1], rest)
    for alternative in item.alternatives:
        yield ((_SEQ, alternative, 0, keep), env, depth)


# ---------------------------------------------------------------- what conditions bind


def surely_binds(items: tuple) -> list[str]:
    """The variables a solution of the conjunction ``items`` surely binds, in order of first binding.

    A belief or rule query binds its variables (``"_"`` aside); an ``|``
    binds those that each of its alternatives binds; a guard and a ``not``
    bind nothing.
    """
    out: list[str] = []
    for item in items:
        kind = type(item)
        if kind is BeliefQuery or kind is RuleQuery:
            names = [a.name for a in item.atom.args if type(a) is Var and a.name != "_"]
        elif kind is Or:
            each = [surely_binds(alt) for alt in item.alternatives]
            names = [n for n in each[0] if all(n in other for other in each[1:])] if each else []
        else:
            continue
        for name in names:
            if name not in out:
                out.append(name)
    return out


def check_rule(rule: ir.Rule) -> None:
    """Refuse a rule that could give a query no value (R27): a constant in its head, or a head variable its body never binds.

    Raises :class:`~profeta_lang.core.errors.SemanticError` at the rule's place.
    """
    head = rule.head
    for a in head.args:
        if type(a) is not Var:
            raise SemanticError(
                f"a rule's head takes variables only: {format_term(a)} in `{head}` is a constant",
                rule.span,
                "write a variable there and say what it must be in the body, with a belief or a guard "
                "(`(lambda: A == \"dock\")`)",
                "rule-head",
            )
    bound = surely_binds(rule.body)
    for a in head.args:
        if a.name == "_" or a.name not in bound:
            what = '"_"' if a.name == "_" else f'the variable "{a.name}"'
            raise SemanticError(
                f"{what} of the rule's head `{head}` is bound by nothing in its body: a query with it unbound "
                "would get no value",
                rule.span,
                f'bind it in the body with a belief or rule query ({head.name}\'s arguments are what a query gets back)',
                "rule-head",
            )


_LOGIC = (RuleQuery, Not, Or)


def uses_logic(items: tuple) -> bool:
    """True when a context holds a rule query, a ``not`` or an ``|`` (which :func:`solve` evaluates)."""
    return any(type(item) in _LOGIC for item in items)


def queried(items: tuple) -> Iterator[ir.Atom]:
    """The atoms of the belief and rule queries of a context, inside ``not`` and ``|`` too, in order."""
    for item in items:
        kind = type(item)
        if kind is BeliefQuery or kind is RuleQuery:
            yield item.atom
        elif kind is Not:
            yield from queried(item.items)
        elif kind is Or:
            for alternative in item.alternatives:
                yield from queried(alternative)
