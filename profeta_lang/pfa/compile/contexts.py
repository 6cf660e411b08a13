"""Compiling a context (a plan's, or a rule's body): beliefs, rule queries, guards, ``not`` and ``|`` (R03, R26, R27)."""

from __future__ import annotations

import warnings
from typing import Any

from ...core import ir
from ...core.entities import Rule
from ...core.errors import ProfetaError
from ...core.ir import DeclKind, Span
from ...engine.pyexec import guard_from_source
from ..syntax import tree as S
from ..syntax.frozen import maker
from .model import KIND_WORDS, PlanError, Unit

# Made for every condition of every plan: without the frozen dataclass's __init__ (:mod:`..syntax.frozen`).
_BeliefQuery, _Guard = maker(ir.BeliefQuery), maker(ir.Guard)


class ContextCompiler:
    """Part of :class:`~.compiler.Compiler`: a context's conditions to IR items."""

    def _context_item(self, item: Any, unit: Unit, env: dict, namespace: dict) -> ir.ContextItem:
        kind = type(item)
        if kind is S.Call:
            ent = self.entity_for(item, env, "context")
            if ent.is_belief and ent.name not in self.queried_as_rules:
                return _BeliefQuery(self.atom_of(item, ent, env, unit))  # the commonest condition, straight away
            return self._query(item, ent, unit, env)
        if kind is S.GuardText:
            span = item.expr_span
            # A guard's text over the same namespace compiles to the same code (programs repeat
            # guards: W7 has one text in 2,500 plans): compiled once, each plan gets its own span.
            # (The namespace is a unit's, which lives as long as the compiler: its id stays its own.)
            key = (item.expr, id(namespace), span.file if span else None) if namespace is unit.namespace else None
            made = self.guards.get(key) if key is not None else None
            if made is None:
                return self._guard(item, namespace, key)
            self._python_warnings(made[1], span, "guard")
            return _Guard(made[0].source, made[0].evaluate, span)
        if kind is S.NotCond:
            return ir.Not(self._conjunction(item.items, unit, env, namespace), item.span)
        if kind is S.OrCond:
            alternatives = []
            failed = False
            for alternative in item.alternatives:
                try:
                    alternatives.append(self._conjunction(alternative, unit, env, namespace))
                except PlanError:
                    failed = True  # each alternative's mistakes are reported
            if failed:
                raise PlanError
            return ir.Or(tuple(alternatives), item.span)
        self.fail(f"`{getattr(item, 'raw', item)}` is not a condition", getattr(item, "span", None))

    def _conjunction(self, items: tuple, unit: Unit, env: dict, namespace: dict) -> tuple:
        """The IR items of a conjunction (inside ``not`` or ``|``); PlanError once each item's mistakes are reported."""
        out = []
        failed = False
        for item in items:
            try:
                out.append(self._context_item(item, unit, env, namespace))
            except PlanError:
                failed = True
        if failed:
            raise PlanError
        return tuple(out)

    def _query(self, item: S.Call, ent: Any, unit: Unit, env: dict) -> ir.BeliefQuery | ir.RuleQuery:
        """A rule query when rules conclude the name (R27: a belief with rules is queried as one), else a belief pattern."""
        if ent.kind is DeclKind.RULE or ent.name in self.queried_as_rules or is_rule_class(ent.cls):
            return ir.RuleQuery(self.atom_of(item, ent, env, unit))
        if not ent.is_belief:
            self.fail(
                f"`{item.name}` is {KIND_WORDS[ent.kind]}; a context holds beliefs, rule queries and `(lambda: ...)` guards",
                item.name_span,
                None,
                "kind",
            )
        return _BeliefQuery(self.atom_of(item, ent, env, unit))

    def _guard(self, item: S.GuardText, namespace: dict, key: tuple | None) -> ir.Guard:
        """A guard whose text was not compiled over this namespace before: compiled, and kept under ``key``."""
        span: Span | None = item.expr_span
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                guard = guard_from_source(item.expr, namespace, span)
            except ProfetaError as exc:
                self.fail(exc.message, exc.span or item.span, exc.hint, "python")
        if key is not None:
            self.guards[key] = (guard, caught)
        self._python_warnings(caught, span, "guard")
        return guard


def is_rule_class(cls: Any) -> bool:
    """A Python class that is a Rule (``class edge(Belief, Rule)``: a belief queried as a rule, as in the DSL)."""
    return isinstance(cls, type) and issubclass(cls, Rule)
