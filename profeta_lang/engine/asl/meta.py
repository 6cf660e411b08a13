"""Jason's internal actions on the agent itself: its intentions and plans as terms, other agents, files.

``.intention``, ``.current_intention``, ``.relevant_plans``, ``.plan_label``,
``.list_plans``, ``.relevant_rules``, ``.drop_event``, ``.fail_goal``,
``.suspended``, ``.eval``, ``.list_files``, ``.create_agent``, ``.kill_agent``.
They register into :mod:`.actions`' tables (imported there).

An intention as a term is ``intention(Id, [im(Label, {Trigger}, {Body}, Unifier), ...])``,
its intended means from the top down, as Jason's ``Intention.getAsTerm``:
the label with its source annotations, the trigger, the steps left, and the
bindings as ``[map(Var, Value), ...]``.
"""

from __future__ import annotations

import itertools
import os
import re
from typing import Any

from . import program as P
from .actions import _context, _step
from .intentions import IM, Intention, PlanFailed
from .solver import solve
from .stdlib.annots import add_annot_sorted
from .terms import PlanTerm, Struct, Var, annot_list, rename, resolve, to_text
from .text import body_text, plan_text, rule_text, trigger_text
from .unify import unify

__all__ = ["im_term", "intention_term", "plan_term", "matching_plans"]


def _steps_left(im: IM) -> tuple:
    out = []
    for s in reversed(im.todo):
        node = getattr(s, "node", None)  # a loop's marker: the loop itself
        out.append(node if node is not None else s)
    return tuple(out)


_numbers = itertools.count(40)


class _Numbered(dict):
    """Fresh variables named as Jason names renamed ones (``_47``)."""

    def get(self, var, default=None):
        if var not in self:
            self[var] = Var(f"_{next(_numbers)}")
        return self[var]


class _Cloned(dict):
    """For :func:`rename`: a bound variable becomes its value, itself cloned; an unbound one stays.

    Jason's ``Unifier.getAsTerm`` clones each value, evaluating nothing: a
    ``math.random`` inside a plan term bound in the intention does not draw.
    """

    def __init__(self, env: dict):
        super().__init__()
        self.env = env

    def get(self, var, default=None):
        value = self.env.get(var)
        return var if value is None else rename(value, self)


def _label_with_source(plan: P.Plan) -> Struct:
    """The label with ``code_line`` and ``code_src`` (Jason's ``addSourceInfoAsAnnots``)."""
    label, span = plan.label, plan.span
    if span is None or not span.file or span.file.startswith("<"):
        return label
    url = span.file if ":" in span.file.split("/")[0] else "file:" + span.file
    for annot in (Struct("code_line", (span.line,)), Struct("code_src", (url,))):
        if annot.functor not in {a.functor for a in annot_list(label.annots) if type(a) is Struct}:
            label = add_annot_sorted(label, annot)
    return label


def im_term(im: IM, current: Any = None) -> Struct:
    """``im(Label, {Trigger}, {Body}, [map(V, Value), ...])`` for one intended means (``current``: the step running)."""
    trig = P.Trigger(im.op, im.kind, resolve(im.literal, im.env))
    steps = _steps_left(im)
    if current is not None:
        steps = (current,) + steps  # Jason takes a step off the body after it ran
    body = rename(PlanTerm(steps, ""), _Numbered()).value  # Jason's makeVarsAnnon: new variables
    keys = _Numbered()
    cloned = _Cloned(im.env)
    unifier = tuple(Struct("map", (keys.get(v), rename(t, cloned))) for v, t in im.env.items() if type(v) is Var)
    return Struct("im", (_label_with_source(im.plan), PlanTerm(trig, trigger_text(trig)), PlanTerm(body, body_text(body)),
                         unifier))


def intention_term(it: Intention, step: Any = None) -> tuple:
    """The intended means of ``it``, top first (``step``: the one its top runs now)."""
    top = it.stack[-1] if it.stack else None
    return tuple(im_term(im, step if im is top else None) for im in reversed(it.stack))


def _state(agent, it: Intention) -> Struct:
    """Jason's state by the intention's place: running (also the one stepping and one whose event is queued),
    suspended, or ``waiting[reason(R)]`` (R: ``wait(Id)[time(Ms)]`` inside a ``.wait(Ms)``)."""
    if it is agent.current or it in agent.running or any(ev.intention is it for ev in agent.events):
        return Struct("running")
    if it.suspended_by_user:
        return Struct("suspended")
    reason = _reason(it)
    if type(reason) is Struct:
        return Struct("waiting", (), (Struct("reason", (reason,)),))
    return Struct("waiting")


@_step(".intention")
def _intention_step(agent, it, im, args, env):
    """``.intention(Id, State[, Stack[, current]])``: an intention of the agent, its state and its stack of goals."""
    for e in _intention(agent, args, env, it):
        return e
    raise PlanFailed("ia_failed", ".intention found no such intention")


def _intention(agent, args, env, current: Intention | None):
    if len(args) == 4 and resolve(args[3], env) == Struct("current"):
        if current is None:
            return
        e = unify(args[0], current.id, env)
        e = e and unify(args[1], Struct("running"), e)
        e = e and unify(args[2], intention_term(current, agent.current_step), e)
        if e is not None:
            yield e
        return
    for other in agent.intentions():
        e = unify(args[0], other.id, env)
        e = e and unify(args[1], _state(agent, other), e)
        if e is not None and len(args) > 2:
            e = unify(args[2], intention_term(other), e)
        if e is not None:
            yield e


@_context(".intention")
def _intention_context(agent, args, env):
    """``.intention(Id, State[, Stack[, current]])``: an intention of the agent, its state and its stack of goals."""
    yield from _intention(agent, args, env, agent.current)


@_step(".current_intention")
def _current_intention(agent, it, im, args, env):
    """``.current_intention(I)``: I is ``intention(Id, Stack)``, the intention running this step."""
    e = unify(args[0], Struct("intention", (it.id, intention_term(it))), env)
    if e is None:
        raise PlanFailed("ia_failed", ".current_intention does not unify")
    return e


def _trigger_of(t: Any) -> P.Trigger | None:
    return P.trigger_of(getattr(t, "value", None))


def plan_term(plan: P.Plan) -> PlanTerm:
    """The plan as a term, its variables new and named as Jason names them (``_71``): a clone, so bound to a
    variable of its own body it stays finite."""
    copy = rename(PlanTerm(plan, ""), _Numbered()).value
    return PlanTerm(copy, plan_text(copy))


def matching_plans(agent, trig: P.Trigger) -> list:
    """The plans whose trigger the given one unifies with (``.relevant_plans``, ``askHow``)."""
    return [plan for plan in agent.plans
            if plan.trigger.op == trig.op and plan.trigger.kind == trig.kind
            and unify(trig.literal, plan.trigger.literal, {}) is not None]


@_context(".relevant_plans")
def _relevant_plans(agent, args, env):
    """``.relevant_plans(Trigger, Plans[, Labels])``: Plans are the plan terms whose trigger unifies with Trigger (Labels their labels)."""
    trig = _trigger_of(resolve(args[0], env))
    if trig is None:
        raise PlanFailed("wrong_arguments", f".relevant_plans takes a trigger term, not {to_text(resolve(args[0], env))}")
    plans = matching_plans(agent, P.Trigger(trig.op, trig.kind, resolve(trig.literal, env)))
    e = unify(args[1], tuple(plan_term(p) for p in plans), env)
    if e is not None and len(args) > 2:
        e = unify(args[2], tuple(p.label for p in plans), e)
    if e is not None:
        yield e


@_context(".plan_label")
def _plan_label(agent, args, env):
    """``.plan_label(P, L)``: P is the plan term of the plan labelled L."""
    label = resolve(args[1], env)
    for plan in agent.plans:
        if type(label) is Struct and plan.label.functor != label.functor:
            continue
        e = unify(args[1], plan.label, env)
        if e is not None:
            e = unify(args[0], plan_term(plan), e)
        if e is not None:
            yield e
            if type(label) is Struct:
                return


@_step(".list_plans")
def _list_plans(agent, it, im, args, env):
    """``.list_plans`` / ``.list_plans(Trigger)``: prints the plans of the library (those for Trigger)."""
    trig = _trigger_of(resolve(args[0], env)) if args else None
    for plan in agent.plans:
        if trig is None or (plan.trigger.op == trig.op and plan.trigger.kind == trig.kind
                            and unify(trig.literal, plan.trigger.literal, {}) is not None):
            agent.say(plan_text(plan) + ".")  # Jason's Plan.toString: a plan of the library ends with "."


@_context(".relevant_rules")
def _relevant_rules(agent, args, env):
    """``.relevant_rules(Head, Rules)``: Rules are the rule terms whose head unifies with Head."""
    lit = resolve(args[0], env)
    if type(lit) is Struct:
        rules = agent.rules.get(lit.key, [])
    else:  # .relevant_rules(_, L): every rule
        rules = [r for group in agent.rules.values() for r in group]
    found = tuple(PlanTerm(r, rule_text(r)) for r in rules if type(lit) is not Struct or unify(lit, r.head, {}) is not None)
    e = unify(args[1], found, env)
    if e is not None:
        yield e


@_context(".eval")
def _eval(agent, args, env):
    """``.eval(R, Query)``: R is ``true`` when Query has a solution, ``false`` otherwise."""
    value = Struct("true") if any(True for _ in solve(agent, args[1], env)) else Struct("false")
    e = unify(args[0], value, env)
    if e is not None:
        yield e


@_step(".drop_event")
def _drop_event(agent, it, im, args, env):
    """``.drop_event(G)``: drops the pending events ``+!G`` that are no intention's subgoal."""
    pattern = resolve(args[0], env)
    for ev in list(agent.events):
        if ev.intention is None and ev.kind == "achieve" and unify(pattern, ev.literal, {}) is not None:
            agent.events.remove(ev)


@_step(".fail_goal")
def _fail_goal(agent, it, im, args, env):
    """``.fail_goal(G)``: each intention pursuing G fails there, as if G's plan had failed (``-!G``)."""
    pattern = resolve(args[0], env)
    for ev in agent.events:
        # A goal not yet intended: its event becomes -!G (Jason's fail_goal.dropInEvent), G failed.
        if ev.op == "+" and ev.kind == "achieve" and unify(pattern, ev.literal, {}) is not None:
            agent.goal_state(ev.literal, "failed", Struct("drop_by_fail_goal"))
            ev.op = "-"
    for other in agent.intentions():
        for k in range(len(other.stack) - 1, -1, -1):
            frame = other.stack[k]
            if frame.op == "+" and frame.kind == "achieve" and unify(pattern, resolve(frame.literal, frame.env), {}) is not None:
                del other.stack[k + 1:]
                if other is it:
                    raise PlanFailed("ia_failed", f"goal {to_text(pattern)} failed by .fail_goal")
                agent.detach(other)
                agent.fail(other, PlanFailed("ia_failed", f"goal {to_text(pattern)} failed by .fail_goal"))
                break


@_context(".suspended")
def _suspended(agent, args, env):
    """``.suspended(G, Why)``: G is a goal of an intention ``.suspend`` suspended, Why the reason."""
    pattern = resolve(args[0], env)
    for other in agent.waiting:
        if not other.suspended_by_user:
            continue
        for frame in other.stack:
            if frame.kind == "achieve" and unify(pattern, resolve(frame.literal, frame.env), {}) is not None:
                e = unify(pattern, resolve(frame.literal, frame.env), env)
                if e is not None and len(args) > 1:
                    e = unify(args[1], _reason(other), e)
                if e is not None:
                    yield e
                break


def _reason(it: Intention) -> Any:
    """Why a suspended intention waits: ``wait(Id)[time(Ms)]`` inside a ``.wait(Ms)``, as Jason says it."""
    sus = it.waiting
    ms = getattr(sus, "ms", None)
    if ms is not None:
        return Struct("wait", (it.id,), (Struct("time", (ms,)),))
    return str(it.id)


@_context(".list_files")
def _list_files(agent, args, env):
    """``.list_files(Folder[, Pattern], L)``: L is the list of the files under Folder whose path matches the regular expression Pattern."""
    folder = resolve(args[0], env)
    pattern = resolve(args[1], env) if len(args) == 3 else ".*"
    if type(folder) is not str or type(pattern) is not str:
        raise PlanFailed("wrong_arguments", ".list_files takes a folder and a pattern, as strings")
    regex = re.compile(pattern)
    found = []
    for root, dirs, files in os.walk(folder):
        dirs.sort()
        for name in sorted(files):
            if regex.fullmatch(name):
                found.append(os.path.join(root, name))
    e = unify(args[-1], tuple(found), env)
    if e is not None:
        yield e


@_step(".create_agent")
def _create_agent(agent, it, im, args, env):
    """``.create_agent(Name[, Source])``: a new agent of the system named Name (a free Name gets the name made), from the ``.asl`` file Source."""
    name = resolve(args[0], env)
    source = resolve(args[1], env) if len(args) > 1 else None
    wanted = name.functor if type(name) is Struct else name if type(name) is str else None
    made = agent.runtime.create_agent(wanted, source if type(source) is str else None, agent)
    if type(name) is Var:
        return unify(name, made, env)
    return None


@_step(".kill_agent")
def _kill_agent(agent, it, im, args, env):
    """``.kill_agent[(Name)]``: the agent Name (this one by default) stops and leaves the system."""
    name = resolve(args[0], env) if args else Struct(agent.name)
    agent.runtime.kill_agent(name.functor if type(name) is Struct else str(name))


# ---------------------------------------------------------------- namespaces (``family::brother(bob)``)


def _namespaces(agent) -> list[str]:
    names = ["default"]
    for bel in agent.bb:
        ns, sep, _ = bel.functor.partition("::")
        if sep and ns not in names:
            names.append(ns)
    for ns in agent.namespace_props or ():
        if ns not in names:
            names.append(ns)
    return names


@_context(".namespace")
def _namespace(agent, args, env):
    """``.namespace(NS)``: NS is a namespace of the agent (backtracks over each)."""
    for ns in _namespaces(agent):
        e = unify(args[0], Struct(ns), env)
        if e is not None:
            yield e


def _props(agent, ns: Any) -> dict:
    table = agent.namespace_props
    if table is None:
        table = agent.namespace_props = {}
    return table.setdefault(ns.functor if type(ns) is Struct else to_text(ns), {})


@_step(".namespace_set_prop")
def _namespace_set_prop(agent, it, im, args, env):
    """``.namespace_set_prop(NS, Key, Value)``: sets a property of the namespace NS."""
    key = resolve(args[1], env)
    _props(agent, resolve(args[0], env))[key] = resolve(args[2], env)


@_context(".namespace_get_prop")
def _namespace_get_prop(agent, args, env):
    """``.namespace_get_prop(NS, K[, V[, Default]])``: its properties, in the order they were set."""
    props = _props(agent, resolve(args[0], env))
    key = resolve(args[1], env)
    if type(key) is not Var and len(args) == 4 and key not in props:
        e = unify(args[2], resolve(args[3], env), env)
        if e is not None:
            yield e
        return
    for k, v in list(props.items()):
        e = unify(args[1], k, env)
        if e is not None and len(args) > 2:
            e = unify(args[2], v, e)
        if e is not None:
            yield e
