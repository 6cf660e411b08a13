"""``rule`` lines (R27): their names declared once pass 1 knows every declaration, their rules compiled in program order.

``rule reachable("A", "B") :- edge("A", "C") & reachable("C", "B")`` declares
``reachable/2`` (no declaration is needed), unless the name is a declared
belief: then a query of it finds those beliefs first, then the rules'
solutions. Every rule of a name has the same arity; a rule's head takes
variables only. What the body must bind is checked by
:mod:`..analysis.rulecheck`.
"""

from __future__ import annotations

from ...core import ir
from ...core.entities import make_rule_class
from ...core.ir import DeclKind
from ...core.terms import is_var_name
from ..syntax import tree as S
from .contexts import is_rule_class
from .model import KIND_WORDS, Entity, PlanError, Unit


class RuleLines:
    """Part of :class:`~.compiler.Compiler`: the ``rule`` lines of every file."""

    def _declare_rule_names(self) -> None:
        """Each rule line's name: new (a rule), a declared belief's, or a mistake (R27)."""
        for node, _unit in self.rule_lines:
            head = node.head
            name, arity = head.name, len(head.args)
            first = self.rule_names.get(name)
            if first is not None:
                if first[0] != arity:
                    self.error(
                        f"rule `{name}` was defined with {first[0]} argument{'s' if first[0] != 1 else ''} at "
                        f"{first[1]}; here with {arity}",
                        head.name_span,
                        "every rule of a name has the same arity (one name, one arity)",
                        "decl-conflict",
                    )
                    self.bad_rules.add(id(node))
                continue
            ent = self.entities.get(name)
            if ent is None:
                cls = make_rule_class(name, _pfa_made=True)
                self.entities[name] = Entity(name, DeclKind.RULE, arity, cls, head.name_span, "pfa")
            elif ent.kind is not DeclKind.RULE and not ent.is_belief or ent.origin == "builtin":
                where = f" at {ent.span}" if ent.span else ""
                self.error(
                    f"`{name}` is {'a built-in ' + ent.kind.value if ent.origin == 'builtin' else KIND_WORDS[ent.kind]}"
                    f"{where}; a rule's name is a new name, or a declared belief's",
                    head.name_span,
                    "give the rule a name of its own",
                    "decl-conflict",
                )
                self.bad_rules.add(id(node))
                continue
            elif ent.arity is not None and ent.arity != arity:
                self.error(
                    f"`{name}` is {KIND_WORDS[ent.kind]} with {ent.arity} argument{'s' if ent.arity != 1 else ''}"
                    f"{' (declared at ' + str(ent.span) + ')' if ent.span else ''}; this rule's head has {arity}",
                    head.name_span,
                    "a rule of a belief's name concludes beliefs of its arity",
                    "decl-conflict",
                )
                self.bad_rules.add(id(node))
                continue
            self.rule_names[name] = (arity, head.name_span)
        self.queried_as_rules = set(self.rule_names)
        self.queried_as_rules.update(n for n, ent in self.entities.items() if is_rule_class(ent.cls))

    def compile_rule(self, node: S.RuleLine, unit: Unit) -> ir.Rule | None:
        """The rule of a ``rule`` line, or None when it has a mistake (each one reported)."""
        if id(node) in self.bad_rules:
            return None
        head = node.head
        failed = False
        for a in head.args:
            if isinstance(a, S.Str) and is_var_name(a.value):
                continue
            failed = True
            text = getattr(a, "raw", None) or getattr(a, "id", None) or "this argument"
            if isinstance(a, S.Str) and a.value == "_":
                self.error(
                    "`\"_\"` cannot be in a rule's head: a query would get no value there",
                    a.span,
                    "name a variable (\"A\") and bind it in the body",
                    "rule-head",
                )
            else:
                self.error(
                    f"a rule's head takes variables only: `{text}` is a constant",
                    a.span,
                    'write a variable ("A") and say in the body what it must be: a belief that binds it, or a guard '
                    '(`(lambda: A == "dock")`)',
                    "rule-head",
                )
        try:
            ent = self.entity_for(head, {}, "rule")
            atom = self.atom_of(head, ent, {}, unit)
        except PlanError:
            return None
        body = []
        for item in node.body:
            try:
                body.append(self._context_item(item, unit, {}, unit.namespace))
            except PlanError:
                failed = True
        if failed:
            return None
        return ir.Rule(atom, tuple(body), node.span, unit.namespace)
