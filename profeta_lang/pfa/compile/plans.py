"""Compiling one plan: its trigger, context (:mod:`.contexts`), body steps and the values in them."""

from __future__ import annotations

import difflib
import warnings
from typing import Any

from ...core import ir
from ...core.errors import ProfetaError, Severity
from ...core.ir import DeclKind, Span, TriggerKind
from ...core.messages import PERFORMATIVES
from ...core.terms import Var, is_var_name, to_term
from ...engine import builtins as pb
from ...engine.pyexec import statement_from_source
from ..syntax import tree as S
from ..syntax.frozen import maker
from .model import (
    KIND_WORDS,
    LITERAL_NAMES,
    BodyList,
    Entity,
    PlanError,
    Thunk,
    Unit,
    atom_name_of,
    describe_value,
    py_value,
)
from .setup import ACCEPT_KIND
from .waits import TIMERS

# The IR nodes a plan is made of, without the frozen dataclass's __init__ (:mod:`..syntax.frozen`).
_Atom, _Trigger, _AddBelief, _DelBelief, _Achieve, _ActionCall, _Statement, _Plan, _Span = map(
    maker,
    (ir.Atom, ir.Trigger, ir.AddBelief, ir.DelBelief, ir.Achieve, ir.ActionCall, ir.Statement, ir.Plan, Span),
)

_UNSET = object()

#: The hint for a rule's name used as a belief (R27).
_RULE_AS_BELIEF = ("rules are not asserted: to keep beliefs of that name as well, declare it a belief too "
                   "(`belief {name}/{n}`); a query of it finds those beliefs first, then the rules' solutions")


class PlanCompiler:
    """Part of :class:`~.compiler.Compiler`: a plan line (or a group's plan) to an :class:`~profeta_lang.core.ir.Plan`."""

    def value_of(self, node: Any, env: dict, unit: Unit, *, group_arg: bool = False) -> Any:
        """The Python value of an argument node (the DSL's meaning)."""
        if isinstance(node, (S.Str, S.Num)):
            return node.value
        if isinstance(node, S.Name):
            return self._lookup(node, env, unit)
        if isinstance(node, S.TupleV):
            return tuple(self.value_of(i, env, unit) for i in node.items)
        if isinstance(node, S.ListV):
            if group_arg:
                return BodyList(node.items, env, unit, node.span)
            return [self.value_of(i, env, unit) for i in node.items]
        if isinstance(node, (S.Call, S.Signed)):
            if group_arg:
                return Thunk(node, env, unit)
            what = f"`{node.name}(...)`" if isinstance(node, S.Call) else f"`{node.sign}{node.call.name}(...)`"
            hint = "arguments are values: strings, numbers, variables in quotes (\"X\") or constants"
            if isinstance(node, S.Call) and node.name == "now" and self.entities.get("now") is None:
                # The engine's time is read where Python runs (a statement or a guard), not passed as a call.
                hint = 'read the time in a statement first, `"T = now()"`, and give "T"'
            self.fail(f"{what} cannot be an argument here", node.span, hint)
        self.fail(f"not a value: {node!r}", getattr(node, "span", None))

    def _lookup(self, node: S.Name, env: dict, unit: Unit) -> Any:
        name = node.id
        if name in env:
            return env[name]
        if name in unit.consts:
            return unit.consts[name]
        if name in LITERAL_NAMES:
            return LITERAL_NAMES[name]
        if name in unit.namespace and name != "__builtins__":
            return unit.namespace[name]
        ent = self.entities.get(name)
        if ent is not None:
            return ent.cls
        if is_var_name(name):
            hint = f'a variable is written in double quotes: "{name}"'
        elif name[:1].islower():
            hint = f'a string constant is written in quotes: "{name}"; or define it: `const {name} = ...`'
        else:
            hint = None
        self.fail(f"unknown name `{name}`", node.span, hint, "undeclared")

    def term_of(self, node: Any, env: dict, unit: Unit) -> Any:
        value = self.value_of(node, env, unit)
        if isinstance(value, BodyList):
            value = [self.value_of(i, value.env, value.unit) for i in value.items]
        if isinstance(value, Thunk):
            self.fail("a call cannot be an argument", node.span)
        return to_term(value)

    def atom_of(self, call: S.Call, ent: Entity, env: dict, unit: Unit) -> ir.Atom:
        terms = self.str_terms
        args = []
        spans = []  # each argument's, for diagnostics (arg_spans)
        for a in call.args:
            kind = type(a)
            if kind is S.Str:  # the commonest argument: what term_of makes of it, looked up
                term = terms.get(a.value, _UNSET)
                if term is _UNSET:
                    term = terms[a.value] = to_term(a.value)
                args.append(term)
                spans.append(a.span)
            elif kind is S.Num:
                args.append(a.value)
                spans.append(a.span)
            else:
                args.append(self.term_of(a, env, unit))
                spans.append(getattr(a, "span", None))
        if ent.arity != len(args):  # else nothing to say (an arity of None: _check_arity notes the use)
            self._check_arity(ent, len(args), call.name_span)
        name = self.atom_names.get(ent.cls)
        if name is None:
            name = self.atom_names[ent.cls] = atom_name_of(ent.cls)
        atom = _Atom(name, tuple(args), call.span)
        self.arg_spans[id(atom)] = tuple(spans)
        return atom


    def compile_plan(self, node: S.Plan, unit: Unit, env: dict, stage: str | None) -> ir.Plan | None:
        before = len(self.diagnostics)
        namespace = unit.namespace
        if env:
            namespace = dict(unit.namespace)
            namespace.update({k: py_value(v) for k, v in env.items()})
        try:
            trigger = self._trigger(node, unit, env)
        except PlanError:
            trigger = None
        context = []
        for item in node.context:
            try:
                context.append(self._context_item(item, unit, env, namespace))
            except PlanError:
                pass
        body = []
        for item, ienv, iunit in self._body_items(node.body, unit, env):
            try:
                body.append(self._step(item, iunit, ienv))
            except PlanError:
                pass
        if trigger is None or (
            len(self.diagnostics) > before and any(d.severity is Severity.ERROR for d in self.diagnostics[before:])
        ):
            self.dropped.append(node)
            return None
        plan = _Plan(trigger, tuple(context), tuple(body), stage, node.span, namespace)
        if self.sites:
            self.plan_sites[id(plan)] = self.sites[-1]
        return plan

    def _trigger(self, node: S.Plan, unit: Unit, env: dict) -> ir.Trigger:
        head = node.head
        sign = node.sign
        role = f"trigger {sign}".strip()
        ent = self.entity_for(head, env, role)
        if ent.kind == DeclKind.GOAL:
            atom = self.atom_of(head, ent, env, unit)
            if sign == "+":
                self.fail(
                    f"`+{head.name}(...)`: `{head.name}` is a goal, and goals are not asserted",
                    head.name_span,
                    f"a goal plan is written `{head.name}(...) >> [ ... ]`, a failure plan `-{head.name}(...) >> [ ... ]`",
                    "kind",
                )
            return _Trigger(TriggerKind.FAIL if sign == "-" else TriggerKind.ACHIEVE, atom, None)
        if ent.is_belief:
            atom = self.atom_of(head, ent, env, unit)
            if sign == "":
                self.fail(
                    f"`{head.name}` is {KIND_WORDS[ent.kind]}: a plan on it starts with `+` or `-`",
                    head.name_span,
                    f"write `+{head.name}(...)` to react when it is asserted; goal plans need a goal "
                    f"(`goal {head.name}/N`)",
                    "kind",
                )
            return _Trigger(TriggerKind.ADD if sign == "+" else TriggerKind.DEL, atom, ent.belief_kind)
        self.fail(
            f"`{head.name}` is {KIND_WORDS[ent.kind]}; a plan is triggered by a belief event or a goal",
            head.name_span,
            "a rule raises no events: query it in a context, or declare it a belief too (`belief "
            f"{head.name}/{len(head.args)}`) and react to the beliefs of that name" if ent.kind == DeclKind.RULE else None,
            "kind",
        )

    def _body_items(self, body: Any, unit: Unit, env: dict):
        if isinstance(body, S.Name):
            name = body.id
            value = env.get(name, unit.consts.get(name))
            if isinstance(value, BodyList):
                return [(i, value.env, value.unit) for i in value.items]
            if isinstance(value, list):
                self.error(
                    f"`{name}` holds a list of values, not of plan steps",
                    body.span,
                    None,
                )
                return []
            if name not in env and name not in unit.consts:
                self.error(
                    f"unknown name `{name}` after `>>`",
                    body.span,
                    "a body is a list in brackets: `>> [ ... ]` (or a group parameter holding one)",
                    "undeclared",
                )
                return []
            self.error(f"`{name}` does not hold a plan body (a list)", body.span)
            return []
        return [(i, env, unit) for i in body]

    def _check_send(self, atom: ir.Atom, direct: bool) -> None:
        """A ``send``/``broadcast`` names a performative and an entity of this program, with its arity (R23).

        Only what is written as constants is checked; the name must be
        declared here too (a fleet's agents share their declarations, often
        through an ``include``), so that a misspelling is found before a peer drops it.
        """
        args = atom.args
        first = 1 if direct else 0
        if len(args) < first + 2:
            return  # the action says so when it runs
        perf, name = args[first], args[first + 1]
        if isinstance(perf, str) and not isinstance(perf, Var) and perf not in PERFORMATIVES:
            close = difflib.get_close_matches(perf, PERFORMATIVES, n=1)
            self.error(f"`{perf}` is not a performative: one of {', '.join(PERFORMATIVES)}", atom.span,
                       f"did you mean `{close[0]}`?" if close else None, "message")
            return
        if not isinstance(name, str) or isinstance(name, Var) or type(perf) is Var:
            return
        ent = self.entities.get(name)
        arity = len(args) - first - 2
        if ent is None:
            self.warning(f"the message names `{name}`, which this program does not declare", atom.span,
                         f"declare `{ACCEPT_KIND.get(perf, 'belief')} {name}/{arity}` (the receiver must accept it too)",
                         "message")
            return
        if ent.arity is not None and ent.arity != arity:
            self.error(f"`{name}` takes {ent.arity} argument{'s' if ent.arity != 1 else ''}, but the message gives {arity}",
                       atom.span, f"see its declaration at {ent.span}" if ent.span else None, "arity")

    def _step(self, item: Any, unit: Unit, env: dict) -> ir.Step:
        if isinstance(item, S.Str):
            return self._statement(item.value, item.raw, item.span)
        if isinstance(item, S.Name):
            if item.id in env:
                value = env[item.id]
                if isinstance(value, Thunk):
                    return self._step(value.node, value.unit, value.env)
                if isinstance(value, str):
                    return self._statement(value, None, item.span)
                self.fail(
                    f"parameter `{item.id}` holds {describe_value(value)}, not a plan step",
                    item.span,
                    "a list of steps is used as a whole body: `>> " + item.id + "`" if isinstance(value, BodyList) else None,
                )
            ent = self.entities.get(item.id)
            if ent is not None:
                self.fail(
                    f"`{item.id}` must be called: write `{item.id}()`",
                    item.span,
                    "beliefs, goals and actions in a body are always written with brackets",
                    "syntax",
                )
            close = difflib.get_close_matches(item.id, list(self.entities), n=1, cutoff=0.6)
            self.fail(
                f"unknown name `{item.id}` in the body",
                item.span,
                (f"did you mean `{close[0]}()`?" if close else "an action is called with brackets: `name()`"),
                "undeclared",
            )
        if isinstance(item, S.Signed):
            call = item.call
            ent = self.entity_for(call, env, "body " + item.sign)
            atom = self.atom_of(call, ent, env, unit)
            if ent.is_belief:
                if item.sign == "+":
                    return _AddBelief(atom, ent.belief_kind)
                return _DelBelief(atom, ent.belief_kind)
            if ent.kind == DeclKind.GOAL:
                if item.sign == "-":
                    return ir.DropGoal(atom)
                self.fail(
                    f"`+{call.name}(...)`: `{call.name}` is a goal; a goal is pursued by naming it",
                    item.span,
                    f"write `{call.name}(...)` to achieve it",
                    "kind",
                )
            self.fail(
                f"`{item.sign}{call.name}(...)`: `{call.name}` is {KIND_WORDS[ent.kind]}, not a belief",
                item.span,
                f"call an action without a sign: `{call.name}(...)`" if ent.kind == DeclKind.ACTION else
                _RULE_AS_BELIEF.format(name=call.name, n=len(call.args)) if ent.kind == DeclKind.RULE else None,
                "kind",
            )
        if isinstance(item, S.Call):
            if item.name == "set_stage" and item.name not in env:
                if len(item.args) != 1:
                    self.fail("`set_stage` takes one argument, the stage's name", item.name_span, None, "arity")
                value = self.value_of(item.args[0], env, unit)
                return pb.set_stage(value, span=item.span)
            if item.name == "wait" and item.name not in env:  # R24, R25 (compile/waits.py)
                return self.wait_step(item, unit, env)
            ent = self.entity_for(item, env, "body")
            atom = self.atom_of(item, ent, env, unit)
            if ent.kind == DeclKind.ACTION:
                if ent.cls is pb.send or ent.cls is pb.broadcast:
                    self._check_send(atom, ent.cls is pb.send)
                elif ent.cls in TIMERS:  # R17: what the timer asserts is declared
                    self.check_timer(atom, ent.cls, item.span)
                return _ActionCall(atom, ent.cls)
            if ent.kind == DeclKind.GOAL:
                return _Achieve(atom)
            if ent.is_belief:
                self.fail(
                    f"`{item.name}` is {KIND_WORDS[ent.kind]}: in a body, write `+{item.name}(...)` to assert it "
                    f"or `-{item.name}(...)` to retract it",
                    item.name_span,
                    None,
                    "kind",
                )
            if ent.kind == DeclKind.RULE:
                self.fail(f"`{item.name}` is a rule: it is queried in a context (after `/`), not run in a body",
                          item.name_span, _RULE_AS_BELIEF.format(name=item.name, n=len(item.args)), "kind")
            self.fail(f"`{item.name}` is a sensor; sensors are added with `sensor {item.name}(...)`", item.name_span)
        what = getattr(item, "raw", None) or type(item).__name__
        self.fail(f"`{what}` is not a plan step", getattr(item, "span", None), None)

    def _statement(self, source: str, raw: str | None, span: Span | None) -> ir.Statement:
        mapped = span
        if span is not None and raw is not None and raw[:1] in "\"'" and "\n" not in source:
            quote = 3 if raw[:3] in ('"""', "'''") else 1
            lead = len(source) - len(source.lstrip(" \t"))
            mapped = _Span(span.file, span.line, span.column + quote + lead, span.end_line, span.end_column)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                stmt = statement_from_source(source, mapped)
            except ProfetaError as exc:
                self.fail(exc.message, exc.span or span, exc.hint, "python")
        self._python_warnings(caught, mapped, "statement")
        # Keep the span of the whole string for diagnostics and traces.
        return _Statement(stmt.source, stmt.code, span)

    def _python_warnings(self, caught: list, span: Span | None, what: str) -> None:
        """Python's own warnings about a snippet (``is`` with a literal, a bad escape) as diagnostics."""
        seen = set()
        for w in caught:
            text = str(w.message)
            if text in seen:
                continue
            seen.add(text)
            self.warning(f"Python warns about this {what}: {text}", span, None, "python")

