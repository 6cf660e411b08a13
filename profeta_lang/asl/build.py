"""Lark's tree of an ``.asl`` text to Jason's terms (:mod:`~profeta_lang.engine.asl.terms`) and program nodes.

One :class:`Builder` per file. Each top-level component (belief, rule,
initial goal, plan, directive) is built with a fresh variable scope: the
same name in one clause is one :class:`Var`, plan terms inside it included
(Jason's variables are names within a clause). Every ``_`` is a new
variable, and so is every ``_Name`` (Jason numbers each one apart), except
``_23name``, which Jason keys by its number.

A construct the project does not run yet raises :class:`Unsupported` at its
place; a mistake Jason's parser reports beyond the grammar (a variable as a
belief, annotations on an internal action) raises :class:`BuildError`.
"""

from __future__ import annotations

from typing import Any

from lark import Tree, v_args
from lark.exceptions import VisitError

from ..core.ir import Span
from ..engine.asl import program as P
from ..engine.asl.terms import TRUE, AnnotVar, Formula, PlanTerm, Struct, Var, atom
from .errors import BuildError, Unsupported
from .termrules import TermRules, is_internal
from ..engine.asl.text import body_text, plan_text, rule_text, trigger_text
from .values import FUNCTIONS, _Body, _Context, _GoalCondition

__all__ = ["Builder", "Include"]


class Include:
    """``{ include("file.asl") }``: the file named, where the directive is."""

    __slots__ = ("file", "span")

    def __init__(self, file: str, span: Span):
        self.file = file
        self.span = span


_TRIGGERS = {
    "add_belief": ("+", "belief"), "del_belief": ("-", "belief"),
    "add_achieve": ("+", "achieve"), "del_achieve": ("-", "achieve"),
    "add_test": ("+", "test"), "del_test": ("-", "test"),
    "meta_achieve": ("^", "achieve"), "meta_test": ("^", "test"), "meta_belief": ("^", "belief"),
}
_SELF = atom("self")


@v_args(meta=True)
class Builder(TermRules):
    """The tree of one file (or one term, one plan) to nodes; ``text`` is the file's text, for plans' sources."""

    def __init__(self, path: str, text: str, functions: dict | None = None):
        super().__init__(visit_tokens=False)
        self.path = path
        self.text = text
        self.scope: dict[str, Var] = {}
        self.warnings: list[BuildError] = []
        #: name -> arities of the functions known here: Jason's, and those a `register_function` added.
        self.functions = functions if functions is not None else dict(FUNCTIONS)

    # ------------------------------------------------------------ entry points

    def component(self, tree: Tree) -> Any:
        """One top-level component, in a scope of its own; raises :class:`BuildError`."""
        self.scope = {}
        return self.build(tree)

    def build(self, tree: Tree) -> Any:
        try:
            return self.transform(tree)
        except VisitError as exc:
            if isinstance(exc.orig_exc, BuildError):
                raise exc.orig_exc from None
            raise

    def _span(self, meta: Any) -> Span:
        if getattr(meta, "empty", True):
            return Span(self.path, 1, 1)
        return Span(self.path, meta.line, meta.column, meta.end_line, meta.end_column)

    # ------------------------------------------------------------ components

    def belief(self, meta, c):
        (lit,) = c
        self._no_var(lit, "a belief", meta)
        return ("belief", lit, self._span(meta))

    def rule(self, meta, c):
        head, body = c
        self._no_var(head, "a rule's head", meta)
        return ("rule", P.Rule(head, body, self._span(meta)))

    def initial_goal(self, meta, c):
        (lit,) = c
        self._no_var(lit, "an initial goal", meta)
        return ("goal", lit, self._span(meta))

    def _no_var(self, lit: Any, what: str, meta: Any) -> None:
        if type(lit) is not Struct:
            raise BuildError(f"{what} cannot be a variable", self._span(meta))

    def plan(self, meta, c):
        label = trigger = context = body = None
        for x in c:
            tx = type(x)
            if tx is P.Trigger:
                trigger = x
            elif tx is _Context:
                context = x.value
            elif tx is _Body:
                body = x.value
            elif tx is _GoalCondition:
                raise Unsupported("goal conditions (`<:`)", x.span)
            else:
                label = x
        span = self._span(meta)
        if type(label) in (Var, AnnotVar):
            raise BuildError("a plan's label is a name (`@name[annotations]`), not a variable", span)
        body = body or ()
        if body and type(body[0]) is P.Action and body[0].term == TRUE:
            body = body[1:]  # `<- true; ...`: Jason drops the leading `true`
        plan = P.Plan(trigger, context, body, label, span, self.text[meta.start_pos : meta.end_pos])
        return ("plan", plan)

    def context(self, meta, c):
        return _Context(c[0])

    def term_only(self, meta, c):
        return c[0]

    def goal_condition(self, meta, c):
        return _GoalCondition(c[0], self._span(meta))

    def plan_body(self, meta, c):
        return _Body(c[0])

    def label(self, meta, c):
        name = c[0]
        annots = c[1].value if len(c) > 1 else ()
        return Struct(name, (), annots)

    def anonymous_label(self, meta, c):
        # No name: the agent gives it Jason's `l__N` (see Plan.label).
        return Struct("", (), c[0].value)

    def var_label(self, meta, c):
        return c[0]

    def label_name(self, meta, c):
        return str(c[0])

    def directive(self, meta, c):
        (pred,) = c
        span = self._span(meta)
        if pred.functor == "register_function":
            return self._register_function(pred, span)
        if pred.functor != "include":
            raise Unsupported(f"the directive `{{ {pred.functor} }}`", span)
        if len(pred.args) != 1 or type(pred.args[0]) is not str:
            if len(pred.args) == 2 and type(pred.args[0]) is str:
                raise Unsupported("including a file into a namespace (`include(File, NS)`)", span)
            raise BuildError('`include` takes the file\'s name as a string: `{ include("file.asl") }`', span)
        return ("include", Include(pred.args[0], span))

    def _register_function(self, pred: Struct, span: Span):
        """``{ register_function("name", N, "pred") }``: ``name(A1..AN)`` is the R of ``pred(A1..AN, R)``."""
        args = pred.args
        if len(args) == 3 and type(args[0]) is str and type(args[1]) is int and type(args[2]) is str:
            name, arity, predicate = args
            self.functions[name] = self.functions.get(name, ()) + (arity,)
            return ("function", name, arity, predicate)
        if len(args) == 1:
            raise Unsupported("functions written in Java (`register_function(\"Class\")`)", span)
        raise BuildError('`register_function` takes a name, an arity and a predicate: ("f", 2, "p")', span)

    def begin_directive(self, meta, c):
        raise Unsupported(f"directive blocks (`{{ begin {c[1].functor} }}` ... `{{ end }}`)", self._span(meta))

    def end_directive(self, meta, c):
        return ("end",)  # its `{ begin ... }` was reported

    def directive_pred(self, meta, c):
        return self.pred(meta, c)

    # ------------------------------------------------------------ triggers

    def __default__(self, data, children, meta):
        kind = _TRIGGERS.get(data)
        if kind is None:
            raise TypeError(f"no builder for the rule {data!r}")  # the grammar and this class disagree
        return P.Trigger(kind[0], kind[1], children[0])

    # ------------------------------------------------------------ bodies

    def body(self, meta, c):
        return tuple(c)

    def add_step(self, meta, c):
        return P.AddBelief(c[0], "start", self._span(meta))

    def add_start_step(self, meta, c):
        return P.AddBelief(c[0], "start", self._span(meta))

    def add_end_step(self, meta, c):
        return P.AddBelief(c[0], "end", self._span(meta))

    def del_step(self, meta, c):
        return P.DelBelief(c[0], self._span(meta))

    def replace_step(self, meta, c):
        return P.Replace(c[0], self._span(meta))

    def add_new_focus_step(self, meta, c):
        return P.AddBelief(c[0], "start", self._span(meta), True)

    def del_new_focus_step(self, meta, c):
        return P.DelBelief(c[0], self._span(meta), True)

    def achieve_step(self, meta, c):
        return P.Achieve(c[0], False, self._span(meta))

    def achieve_new_step(self, meta, c):
        return P.Achieve(c[0], True, self._span(meta))

    def test_step(self, meta, c):
        return P.Test(c[0], self._span(meta))

    def _plan_arg(self, term: PlanTerm, meta: Any) -> PlanTerm:
        if type(term.value) is not P.Plan:
            raise BuildError(
                "`+{ ... }` and `-{ ... }` take a plan or a rule: `+{ +!g <- a }`, `+{ p(X) :- q(X) }`",
                self._span(meta),
            )
        return term

    def add_plan_step(self, meta, c):
        # `+{ +!g <- a }` adds a plan (Jason's `.add_plan(P, self, begin)`), `+{ p :- q }` a rule.
        if type(c[0].value) is P.Rule:
            return P.AddBelief(c[0], "start", self._span(meta))
        pt = self._plan_arg(c[0], meta)
        return P.Internal(Struct(".add_plan", (pt, _SELF, atom("begin"))), self._span(meta))

    def add_plan_end_step(self, meta, c):
        if type(c[0].value) is P.Rule:
            return P.AddBelief(c[0], "end", self._span(meta))
        pt = self._plan_arg(c[0], meta)
        return P.Internal(Struct(".add_plan", (pt, _SELF, atom("end"))), self._span(meta))

    def remove_plan_step(self, meta, c):
        if type(c[0].value) is P.Rule:
            return P.DelBelief(c[0], self._span(meta))
        pt = self._plan_arg(c[0], meta)
        return P.Internal(Struct(".remove_plan", (pt,)), self._span(meta))

    def expr_step(self, meta, c):
        (t,) = c
        span = self._span(meta)
        tt = type(t)
        if tt is Formula:
            return P.Check(t, span)
        if tt is Struct:
            if is_internal(t.functor):
                if t.annots:
                    raise BuildError(f"an internal action has no annotations: `{t.functor}`", span)
                return P.Internal(t, span)
            return P.Action(t, span)
        if tt is Var or tt is AnnotVar:
            # A variable's value runs in its place: a plan body term, an action, an internal action.
            return P.PlanGoal(t, span)
        raise BuildError(
            "this is a value, not a step of the body",
            span,
            "a step is an action `a(X)`, `.print(X)`, `!g`, `?b`, `+b`, `-b`, `-+b` or a condition such as `X = Y + 1`",
        )

    def step_literal(self, meta, c):
        return c[0]

    def block(self, meta, c):
        return c[0] if c else ()

    def if_statement(self, meta, c):
        branches = [(c[0], c[1])]
        otherwise: tuple = ()
        for part in c[2:]:
            if part[0] == "elif":
                branches.append(part[1:])
            else:
                otherwise = part[1]
        return P.If(tuple(branches), otherwise, self._span(meta))

    def elif_part(self, meta, c):
        return ("elif", c[0], c[1])

    def else_part(self, meta, c):
        return ("else", c[0])

    def while_statement(self, meta, c):
        return P.While(c[0], c[1], self._span(meta))

    def for_statement(self, meta, c):
        return P.For(c[0], c[1], self._span(meta))

    # ------------------------------------------------------------ plan terms

    def empty_body_term(self, meta, c):
        return PlanTerm((), "")

    def _plan_term(self, meta, label, trigger, rest) -> PlanTerm:
        context = body = None
        for x in rest:
            if type(x) is _Context:
                context = x.value
            else:
                body = x.value
        plan = P.Plan(trigger, context, body or (), label, self._span(meta), self.text[meta.start_pos : meta.end_pos])
        return PlanTerm(plan, plan_text(plan))

    def plan_term(self, meta, c):
        return self._plan_term(meta, c[0], c[1], c[2:])

    def trigger_term(self, meta, c):
        trigger, rest = c[0], c[1:]
        if rest:
            return self._plan_term(meta, None, trigger, rest)
        if trigger.kind == "belief" and trigger.op != "^":
            # `{ +b }` is a body that adds b (Jason reads it so), `{ +!g }` a trigger.
            step = self._belief_step(trigger, meta)
            return PlanTerm((step,), body_text((step,)))
        return PlanTerm(trigger, trigger_text(trigger))

    def _belief_step(self, trigger: P.Trigger, meta: Any) -> Any:
        if trigger.op == "+":
            return P.AddBelief(trigger.literal, "start", self._span(meta))
        return P.DelBelief(trigger.literal, self._span(meta))

    def belief_body_term(self, meta, c):
        trigger = c[0]
        if trigger.kind != "belief" or trigger.op == "^":
            raise BuildError(
                "`;` after a trigger: a plan term's body follows `<-`", self._span(meta), "write `{ +!g <- a; b }`"
            )
        steps = (self._belief_step(trigger, meta),) + (c[1] if len(c) > 1 else ())
        return PlanTerm(steps, body_text(steps))

    def term_context(self, meta, c):
        return _Context(c[0])

    def term_body(self, meta, c):
        return _Body(c[0])

    def body_term(self, meta, c):
        steps = tuple(c)
        return PlanTerm(steps, body_text(steps))

    def rule_term(self, meta, c):
        head, body = c
        if type(head) is not P.Action:
            raise BuildError("a rule's head is a literal: `{ p(X) :- q(X) }`", self._span(meta))
        rule = P.Rule(head.term, body, self._span(meta))
        return PlanTerm(rule, rule_text(rule))
