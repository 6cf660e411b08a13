"""Plans and plan bodies as Jason prints them (``Plan.toASString``, ``PlanBodyImpl.toString``).

What a :class:`~profeta_lang.engine.asl.terms.PlanTerm`'s ``text`` holds,
without the braces the term adds: ``@l[atomic] +!g(X) : c(X) <- a; !h``.
Jason's statements are internal actions underneath, and print so:
``if (c) { a } else { b }`` is ``.if_then_else(c,a,b)``, ``while`` is
``.loop``, ``for`` is ``.foreach``.
"""

from __future__ import annotations

from typing import Any

from . import program as P
from .terms import Struct, to_text

__all__ = ["plan_text", "body_text", "step_text", "trigger_text", "rule_text"]


def trigger_text(trigger: P.Trigger) -> str:
    """``+!g(X)``: Jason's ``Trigger.toString``."""
    return str(trigger)


def _label_text(label: Any) -> str:
    if type(label) is Struct and label.functor == "":  # `@[atomic]`: the agent names it
        return "@" + to_text(Struct("", (), label.annots))
    return "@" + to_text(label)


def plan_text(plan: P.Plan) -> str:
    """``@label +trigger : context <- body`` (no final ``.``, no braces)."""
    out = _label_text(plan.label) + " " if plan.label is not None else ""
    out += trigger_text(plan.trigger)
    if plan.context is not None and plan.context != Struct("true"):  # Jason prints no `: true`
        out += " : " + to_text(plan.context)
    if plan.body:
        out += " <- " + body_text(plan.body)
    return out


def rule_text(rule: P.Rule) -> str:
    """``head :- body``."""
    return to_text(rule.head) + " :- " + to_text(rule.body)


def body_text(body: tuple) -> str:
    """The steps separated by ``; ``."""
    return "; ".join(step_text(s) for s in body)


_MARKS = {P.Test: "?", P.DelBelief: "-", P.Replace: "-+"}


def step_text(step: Any) -> str:
    """One body step as Jason prints it."""
    t = type(step)
    if t is P.Action or t is P.Internal or t is P.PlanGoal:
        return to_text(step.term)
    if t is P.Achieve:
        return ("!!" if step.new else "!") + to_text(step.literal)
    if t is P.AddBelief:
        # Jason's `+b` and `+<b` are one kind (printed `+`); `+>b` prints `+>`.
        return ("+>" if step.where == "end" else "+") + to_text(step.literal)
    if t in _MARKS:
        return _MARKS[t] + to_text(step.literal)
    if t is P.Check:
        return to_text(step.formula)
    if t is P.If:
        return _if_text(step.branches, step.otherwise)
    if t is P.While:
        return f".loop({to_text(step.condition)},{body_text(step.body)})"
    if t is P.For:
        return f".foreach({to_text(step.condition)},{body_text(step.body)})"
    return to_text(step)


def _if_text(branches: tuple, otherwise: tuple) -> str:
    (cond, then), rest = branches[0], branches[1:]
    out = f".if_then_else({to_text(cond)},{body_text(then)}"
    if rest:
        out += "," + _if_text(rest, otherwise)
    elif otherwise:
        out += "," + body_text(otherwise)
    return out + ")"
