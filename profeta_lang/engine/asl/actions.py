"""Jason's internal actions that need the agent: printing, messages, goals and intentions, time, plans.

Two kinds (the pure ones, on terms alone, are in :mod:`.stdlib`):

* ``STEP``: run as a body step, ``fn(agent, intention, im, args, env) -> env | None``;
  they may raise :class:`~.agent.PlanFailed` or :class:`~.agent.Suspend` (``.wait``);
* ``CONTEXT``: usable in a context too, ``fn(agent, args, env) -> iterator of envs``.
"""

from __future__ import annotations

from typing import Any, Callable

from . import program as P
from .intentions import PlanFailed, Suspend
from .solver import holds_once, solve
from .stdlib import function, print_args
from .terms import (
    AnnotVar,
    ArithmeticError_,
    Formula,
    PlanTerm,
    Struct,
    annot_list,
    resolve,
    to_text,
)
from .unify import unify, unify_annots

__all__ = ["STEP", "CONTEXT"]

STEP: dict[str, Callable] = {}
CONTEXT: dict[str, Callable] = {}


def _step(name: str) -> Callable:
    def register(fn: Callable) -> Callable:
        STEP[name] = fn
        return fn
    return register


def _context(name: str) -> Callable:
    def register(fn: Callable) -> Callable:
        CONTEXT[name] = fn
        return fn
    return register


def _arity(name: str, args: tuple, *allowed: int) -> None:
    if len(args) not in allowed:
        want = " or ".join(str(n) for n in allowed)
        raise PlanFailed("wrong_arguments", f"{name} takes {want} arguments, not {len(args)}")


# ---------------------------------------------------------------- printing


@_step(".print")
def _print(agent, it, im, args, env):
    """``.print(T1, ..., Tn)``: prints the terms on the agent's console, strings without their quotes."""
    agent.say(print_args(args, env))


@_step(".println")
def _println(agent, it, im, args, env):
    """``.println(T1, ..., Tn)``: as ``.print`` (Jason's console adds the line break either way)."""
    agent.say(print_args(args, env))


#: The levels of ``.log`` that Jason's console shows (its default logging: ``info`` and above).
SHOWN_LEVELS = frozenset(("severe", "warning", "info"))


@_step(".log")
def _log(agent, it, im, args, env):
    """``.log(level, args...)``: as ``.print`` for ``severe``, ``warning`` and ``info``; ``fine`` and below are not shown."""
    level = resolve(args[0], env) if args else None
    if type(level) is Struct and level.functor not in SHOWN_LEVELS:
        return
    agent.say(print_args(args[1:], env))


# ---------------------------------------------------------------- control


@_step(".fail")
def _fail(agent, it, im, args, env):
    """``.fail`` / ``.fail(error(E), error_msg(M), ...)``: the plan fails, with those annotations on the failure."""
    msg = ""
    error = "ia_failed"
    for a in args:
        a = resolve(a, env)
        if type(a) is Struct and a.functor == "error_msg" and a.args:
            msg = a.args[0] if type(a.args[0]) is str else to_text(a.args[0])
        elif type(a) is Struct and a.functor == "error" and a.args:
            error = to_text(a.args[0])
    raise PlanFailed(error, msg)


@_step(".stopMAS")
def _stop_mas(agent, it, im, args, env):
    """``.stopMAS``: stops the whole system, every agent."""
    agent.runtime.stop()


@_step(".nano_time")
def _nano_time(agent, it, im, args, env):
    """``.nano_time(T)``: T is the current time in nanoseconds (the system's clock, virtual or not)."""
    _arity(".nano_time", args, 1)
    return _bind(args[0], int(agent.clock.now() * 1_000_000_000), env)


def _bind(var: Any, value: Any, env: dict) -> dict:
    e = unify(var, value, env)
    if e is None:
        raise PlanFailed("ia_failed", f"cannot unify {to_text(resolve(var, env))} with {to_text(value)}")
    return e


@_step(".wait")
def _wait(agent, it, im, args, env):
    """``.wait(ms)``, ``.wait("+b(X)")`` / ``.wait({+b(X)})`` with an optional timeout (ms) and elapsed-time variable."""
    first = resolve(args[0], env) if args else None
    now = agent.clock.now()
    if type(first) in (int, float):
        sus = Suspend(until=agent.clock.plus(now, first / 1000.0), what=f"{first} ms")
        sus.ms = first
        raise sus
    pattern = _event_pattern(agent, first)
    condition = None
    if pattern is None:
        if type(first) not in (Struct, Formula):
            raise PlanFailed("wrong_arguments", f".wait takes a time in ms, an event or a condition, not {to_text(first)}")
        condition = args[0]  # .wait(Condition[, Timeout[, Elapsed]]): until it holds
    timeout = resolve(args[1], env) if len(args) > 1 else None
    until = agent.clock.plus(now, timeout / 1000.0) if type(timeout) in (int, float) else None
    elapsed = args[2] if len(args) > 2 else None

    def on_wake(im2):
        if elapsed is not None:
            im2.env = _bind(elapsed, int((agent.clock.now() - now) * 1000), im2.env)

    def on_wake_now(e):
        return _bind(elapsed, 0, e) if elapsed is not None else e

    def on_timeout(im2):
        if elapsed is None:
            raise PlanFailed("wait_timeout", f"timeout in .wait({to_text(first)})")
        im2.env = _bind(elapsed, -1, im2.env)

    if condition is not None:
        e = holds_once(agent, condition, env)
        if e is not None:
            return on_wake_now(e)
    raise Suspend(until=until, pattern=pattern, on_wake=on_wake, on_timeout=on_timeout, what=to_text(first),
                  condition=condition)


def _event_pattern(agent, t: Any) -> tuple | None:
    if type(t) is str:
        parse = agent.runtime.parse_trigger
        if parse is None:
            return None
        try:
            trig = parse(t)
        except Exception:
            return None
        return (trig.op, trig.kind, trig.literal)
    if type(t) is PlanTerm:
        trig = P.trigger_of(t.value)
        if trig is not None:
            return (trig.op, trig.kind, trig.literal)
    return None


# ---------------------------------------------------------------- messages


@_step(".send")
def _send(agent, it, im, args, env):
    """``.send(To, Performative, Content)``, and ``.send(To, askOne|askAll, Content, Answer[, Timeout])``."""
    _arity(".send", args, 3, 4, 5)
    to = resolve(args[0], env)
    perf = resolve(args[1], env)
    content = resolve(args[2], env)
    receivers = to if type(to) is tuple else (to,)
    perf_name = perf.functor if type(perf) is Struct else str(perf)
    if len(args) >= 4 and perf_name in ("askOne", "askAll", "askHow"):
        answer = args[3]
        timeout = resolve(args[4], env) if len(args) == 5 else None
        msg_id = agent.runtime.send(agent, receivers[0], perf_name, content, expects_reply=True)
        until = agent.clock.plus(agent.clock.now(), timeout / 1000.0) if type(timeout) in (int, float) else None

        def on_timeout(im2):
            im2.env = _bind(answer, Struct("timeout"), im2.env)

        raise Suspend(until=until, reply=(msg_id, answer), on_timeout=on_timeout, what=f"an answer to {msg_id}")
    reply_to = resolve(args[3], env) if len(args) == 4 else None  # .send(S, tell, C, MsgId): an answer
    if type(reply_to) is Struct and not reply_to.args:  # (a message id is an atom, as in Jason: mid3)
        reply_to = reply_to.functor
    for r in receivers:
        agent.runtime.send(agent, r, perf_name, content, in_reply_to=reply_to if type(reply_to) is str else None)
    return None


@_step(".broadcast")
def _broadcast(agent, it, im, args, env):
    """``.broadcast(Performative, Content)``: sends the message to every other agent of the system."""
    _arity(".broadcast", args, 2)
    perf = resolve(args[0], env)
    content = resolve(args[1], env)
    for name in agent.runtime.agent_names():
        if name != agent.name:
            agent.runtime.send(agent, Struct(name), perf.functor if type(perf) is Struct else str(perf), content)


@_context(".my_name")
def _my_name(agent, args, env):
    """``.my_name(N)``: N is this agent's name (an atom)."""
    e = unify(args[0], Struct(agent.name), env)
    if e is not None:
        yield e


@_context(".all_names")
def _all_names(agent, args, env):
    """``.all_names(L)``: L is the list of the names of the agents in the system."""
    e = unify(args[0], tuple(Struct(n) for n in agent.runtime.agent_names()), env)
    if e is not None:
        yield e


# ---------------------------------------------------------------- the belief base


@_context(".findall")
def _findall(agent, args, env):
    """``.findall(T, Query, L)``: L is the list of T for each solution of Query (beliefs and rules), in order."""
    if len(args) != 3:
        raise PlanFailed("wrong_arguments", ".findall takes 3 arguments")
    found = tuple(resolve(args[0], e) for e in solve(agent, args[1], env))
    e = unify(args[2], found, env)
    if e is not None:
        yield e


@_context(".setof")
def _setof(agent, args, env):
    """``.setof(T, Query, S)``: as ``.findall``, the list sorted and without duplicates."""
    from .stdlib import sort_key

    found: list = []
    for e in solve(agent, args[1], env):
        v = resolve(args[0], e)
        if v not in found:
            found.append(v)
    found.sort(key=sort_key)
    e = unify(args[2], tuple(found), env)
    if e is not None:
        yield e


@_context(".count")
def _count(agent, args, env):
    """``.count(Query, N)``: N is how many solutions Query has (beliefs and rules)."""
    if len(args) != 2:
        raise PlanFailed("wrong_arguments", ".count takes 2 arguments")
    n = sum(1 for _ in solve(agent, args[0], env))
    e = unify(args[1], n, env)
    if e is not None:
        yield e


@_step(".abolish")
def _abolish(agent, it, im, args, env):
    """``.abolish(b(_))``: every belief the pattern unifies with goes (with its annotations: those only); no events."""
    pattern = resolve(args[0], env)
    if type(pattern) is AnnotVar:  # _[source(ag2)]: any belief with those annotations
        beliefs = list(agent.bb)
        annots = pattern.annots
    elif type(pattern) is Struct:
        beliefs = agent.bb.candidates(pattern.key)
        annots = pattern.annots
    else:
        raise PlanFailed("wrong_arguments", f".abolish takes a literal, not {to_text(pattern)}")
    for bel in beliefs:
        if type(pattern) is Struct and unify(Struct(pattern.functor, pattern.args, (), pattern.neg),
                                             Struct(bel.functor, bel.args, (), bel.neg), {}) is None:
            continue
        if annots:
            e = unify_annots(annots, bel.annots, {})
            if e is None:
                continue
            agent.bb.remove(Struct(bel.functor, bel.args, tuple(resolve(a, e) for a in annot_list(annots)), bel.neg))
        else:
            agent.bb.remove(Struct(bel.functor, bel.args, (), bel.neg))


# ---------------------------------------------------------------- plans


@_step(".add_plan")
def _add_plan(agent, it, im, args, env):
    """``.add_plan(P[, Source[, begin|end]])``: P a plan term, its text, or a list of them; labelled ``source(Source)``."""
    plans = resolve(args[0], env)
    source = resolve(args[1], env) if len(args) > 1 else Struct("self")
    at_start = len(args) > 2 and resolve(args[2], env) == Struct("begin")
    for p in plans if type(plans) is tuple else (plans,):
        plan = _plan_of(agent, p)
        if plan is None:
            raise PlanFailed("wrong_arguments", f".add_plan: not a plan: {to_text(p)}")
        agent.add_plan(plan, at_start=at_start, source=source, written=False)


def _plan_of(agent, p: Any):
    if type(p) is PlanTerm and hasattr(p.value, "trigger"):
        return p.value
    if type(p) is str and agent.runtime.parse_plan is not None:
        try:
            return agent.runtime.parse_plan(p)
        except Exception:
            return None
    return None


@_step(".remove_plan")
def _remove_plan(agent, it, im, args, env):
    """``.remove_plan(L[, Source])``: the plans of those labels (a label or a list) whose source is Source (self)."""
    labels = resolve(args[0], env)
    source = resolve(args[1], env) if len(args) > 1 else Struct("self")
    for label in labels if type(labels) is tuple else (labels,):
        if type(label) is Struct:
            agent.remove_plan(label.functor, source)


@_step(".at")
def _at(agent, it, im, args, env):
    """``.at("now +2 s", {+!g})``: the event happens then (``ms``, ``s``, ``m``, ``h``; ``now +N`` or ``N``)."""
    when = resolve(args[0], env)
    ev = resolve(args[1], env)
    seconds = _when(when)
    pattern = _event_pattern(agent, ev)
    if seconds is None or pattern is None:
        raise PlanFailed("wrong_arguments", f".at({to_text(when)}, {to_text(ev)})")
    agent.runtime.at(agent, agent.clock.plus(agent.clock.now(), seconds), pattern)


def _when(text: Any) -> float | None:
    if type(text) in (int, float):
        return text / 1000.0
    if type(text) is not str:
        return None
    words = text.replace("now", "").replace("+", " ").split()
    if not words:
        return 0.0
    try:
        n = float(words[0])
    except ValueError:
        return None
    unit = words[1] if len(words) > 1 else "ms"
    scale = {"ms": 0.001, "milliseconds": 0.001, "s": 1, "seconds": 1, "second": 1, "m": 60, "minutes": 60,
             "minute": 60, "h": 3600, "hours": 3600, "hour": 3600, "d": 86400, "days": 86400, "day": 86400}.get(unit)
    return None if scale is None else n * scale



@function(".count", arity=1, ground=False)  # (its query has variables)
def _count_function(args: tuple, ctx) -> int:
    """``.count(b(_))`` as a value (``N = .count(b(_)) + 1``): how many solutions the agent finds for it."""
    if ctx is None:
        raise ArithmeticError_(".count needs an agent's step")
    return sum(1 for _ in solve(ctx, args[0], {}))
