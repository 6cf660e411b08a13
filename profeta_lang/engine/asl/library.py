"""An agent's rules and plan library: adding and removing them, and the plans relevant to an event.

Part of :class:`~.agent.AslAgent` (a mixin). Plans are kept in source order
(``plans``), indexed by their trigger's key (``_index``; a trigger whose
literal is a variable, ``+!X``, is in ``_var_plans``), with the candidates of an
event key (``_candidates``) and the compiled closures of a plan (``_compiled``)
cached until a plan comes or goes.
"""

from __future__ import annotations

from typing import Any

from . import program as P
from .compiled import compiled, find_candidates
from .intentions import SELF
from .stdlib import sort_key
from .terms import PlanTerm, Struct, annot_list, interned
from .unify import unify

__all__ = ["Library"]


class Library:
    """The rules and plans of an :class:`~.agent.AslAgent`.

    Its state is the agent's slots: ``user_kqml``, True once some plan of the agent's own takes
    ``+!kqml_received`` (every message then goes through that event, Jason's ``hasUserKqmlReceivedPlans``;
    it stays set when the plan goes), and ``_label_annots``, id(plan) -> (plan, its label's annotations)
    for a program's plans, shared by the agents of a system (its ``label_annots``; None: each agent
    makes its own).
    """

    __slots__ = ()

    def add_rule(self, rule: P.Rule, *, at_start: bool = False) -> None:
        """Add a rule after (or before) the others of its head's key."""
        rules = self.rules.setdefault(rule.head.key, [])
        (rules.insert(0, rule) if at_start else rules.append(rule))

    def remove_rule(self, rule: P.Rule) -> bool:
        """Remove the first rule that unifies with ``rule`` (head and body)."""
        rules = self.rules.get(rule.head.key, [])
        for i, r in enumerate(rules):
            if unify(PlanTerm(rule, ""), PlanTerm(r, ""), {}) is not None:
                del rules[i]
                return True
        return False

    def add_plan(self, plan: P.Plan, *, at_start: bool = False, source: Any = None, written: bool = True) -> None:
        """Add a plan to the library (at the end, or first), labelled as Jason does when it has no label."""
        # A copy: a program's plans are shared by the agents that run it (and by a parse cache).
        plan = P.Plan(plan.trigger, plan.context, plan.body, self._label(plan, source, written), plan.span, plan.source)
        self._candidates.clear()
        self._chosen.clear()
        lit = plan.trigger.literal
        if plan.trigger.op == "^":
            self._meta_plans = True
        if type(lit) is Struct and lit.functor in ("jag_sleeping", "jag_awaking") and not lit.args:
            self._sleep_plans = True
        if type(lit) is Struct and lit.functor == "kqml_received":
            self.user_kqml = True
        if type(lit) is not Struct:  # +!X, -!P[error(E)]: relevant to any goal
            (self._var_plans.insert(0, plan) if at_start else self._var_plans.append(plan))
        else:
            key = interned((plan.trigger.op, plan.trigger.kind, lit.functor, len(lit.args), lit.neg))
            bucket = self._index.setdefault(key, [])
            (bucket.insert(0, plan) if at_start else bucket.append(plan))
        (self.plans.insert(0, plan) if at_start else self.plans.append(plan))

    def _label(self, plan: P.Plan, source: Any, written: bool = True) -> Struct:
        """The plan's label as Jason makes it: ``p__N`` when it has none, with ``code_line``, ``code_src``, ``source``, ``url``."""
        label = plan.label
        name = label.functor if label is not None and label.functor else f"p__{next(self._label_ids)}"
        # A program's plan gets the same annotations in each agent that runs it: made once, kept by the system
        # (by the plan, which the entry keeps so that its id stays its own).
        cache = self._label_annots if source is None and written else None
        if cache is not None:
            hit = cache.get(id(plan))
            if hit is not None and hit[0] is plan:
                return Struct(name, (), hit[1])
        annots = list(annot_list(label.annots)) if label is not None else []
        names = {a.functor for a in annots if type(a) is Struct}
        span = plan.span
        if written and span is not None and span.file and not span.file.startswith("<"):
            url = span.file if ":" in span.file.split("/")[0] else "file:" + span.file
            if "url" not in names:  # (code_line and code_src are added where an intention shows it: .intention)
                annots.append(Struct("url", (url,)))
        if "source" not in names:
            annots.append(Struct("source", (source if source is not None else SELF,)))
        annots.sort(key=sort_key)
        made = tuple(annots)
        if cache is not None:
            cache[id(plan)] = (plan, made)
        return Struct(name, (), made)

    def remove_plan(self, label: str, source: Any = None) -> bool:
        """Remove the plan labelled ``label`` (whose ``source`` is ``source``, when given)."""
        for plan in self.plans:
            if plan.label is not None and plan.label.functor == label:
                if source is not None and Struct("source", (source,)) not in annot_list(plan.label.annots):
                    continue
                self.plans.remove(plan)
                self._compiled.pop(plan, None)
                self._candidates.clear()
                self._chosen.clear()
                for bucket in list(self._index.values()) + [self._var_plans]:
                    if plan in bucket:
                        bucket.remove(plan)
                return True
        return False

    def candidates(self, op: str, kind: str, lit: Any) -> tuple:
        """The plans whose trigger may unify with the event, in library order (a tuple, kept until a plan comes or goes)."""
        if type(lit) is Struct:
            key = (op, kind, lit.functor, len(lit.args), lit.neg)
            found = self._candidates.get(key)
            if found is None:  # (no +!X plan: the index's bucket, whose key is this one; else the merge)
                found = tuple(self._index.get(key, ())) if not self._var_plans else \
                    tuple(find_candidates(self, op, kind, lit))
                self._candidates[interned(key)] = found  # (the key the closures hold: terms.interned)
            return found
        key = (op, kind)
        found = self._candidates.get(key)
        if found is None:
            found = self._candidates[key] = tuple(find_candidates(self, op, kind, lit))
        return found

    def relevant(self, op: str, kind: str, lit: Any) -> list[tuple[P.Plan, dict]]:
        """Each plan whose trigger unifies with the event's, with those bindings."""
        out = []
        for plan in self.candidates(op, kind, lit):
            env = unify(plan.trigger.literal, lit, {})
            if env is not None:
                out.append((plan, env))
        return out

    def has_relevant(self, op: str, kind: str, lit: Any) -> bool:
        for plan in self.candidates(op, kind, lit):
            cp = compiled(self, plan)
            if (cp.match(lit) if cp is not None else unify(plan.trigger.literal, lit, {})) is not None:
                return True
        return False
