"""The trace of a Jason agent: what its reasoning cycle decided, as records for ``profeta run --trace``.

An :class:`AslTracer` is an observer the agent calls at its decisions when
one is set (``agent.tracer``; None, the default, costs one test per hook):
the event selected, the plan chosen (label, ``file:line``, bindings), each
step run, belief changes, messages in and out, failures with their error
annotations, intentions dropped, waits. Each call becomes one record, a
plain dict of strings and numbers (docs/trace.md, "Jason's agents"), given
to every sink in turn; :mod:`profeta_lang.views.asl_trace` writes them as
text or JSON lines. A cycle's ``cycle`` record comes before its first other
record, so cycles in which nothing happened are left out.

:class:`AslObserver` is the set of hooks, each doing nothing: the tracer
is one observer, the test plugin's watch (``testing/asl_watch.py``) another,
and :func:`observe` puts several on one system (an :class:`AslObservers`
fans each call out to them), so a run can be traced and watched at once.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable

from . import program as P
from .intentions import _ForNext, _WhileAgain
from .terms import ArithmeticError_, Struct, Var, annot_list, resolve, to_text

__all__ = ["AslObserver", "AslObservers", "AslTracer", "attach", "observe", "unobserve", "HOOKS", "step_text", "event_text", "plan_head", "where", "bindings_text"]

_MARK = {"belief": "", "achieve": "!", "test": "?"}


def event_text(op: str, kind: str, lit: Any) -> str:
    """An event as Jason prints it: ``+!count[source(self)]``, ``-b(1)[source(percept)]``."""
    return op + _MARK[kind] + to_text(lit)


def where(span: Any) -> str | None:
    """``file:line`` of a span, or None."""
    return f"{span.file}:{span.line}" if span is not None and span.file else None


def plan_head(plan: P.Plan) -> str:
    """A plan's label, trigger and context, as written: ``@p__1 +!g(X) : X > 1``."""
    out = ""
    label = plan.label
    if label is not None:  # the annotations the agent adds to every label (source, url) left out
        kept = tuple(a for a in annot_list(label.annots) if not (type(a) is Struct and a.functor in ("source", "url")))
        out = "@" + to_text(Struct(label.functor, (), kept)) + " "
    out += str(plan.trigger)
    if plan.context is not None and plan.context != Struct("true"):
        out += " : " + to_text(plan.context)
    return out


def _label(plan: P.Plan) -> str | None:
    return plan.label.functor if plan.label is not None else None


def _value(t: Any, env: dict) -> str:
    try:
        return to_text(resolve(t, env))
    except (ArithmeticError_, RecursionError):  # the step fails evaluating it: shown as written
        return to_text(t)


def bindings_text(env: dict) -> dict[str, str]:
    """The named variables an intended means has bound, name -> value text (anonymous ones left out)."""
    out: dict[str, str] = {}
    for var in env:
        if type(var) is Var and not var.anonymous and var.name not in out:
            value = _value(var, env)
            if value != var.name:
                out[var.name] = value
    return out


_STEP_MARKS = {P.Test: "?", P.DelBelief: "-", P.Replace: "-+"}


def step_text(s: Any, env: dict) -> str:
    """A body step as Jason writes it, its variables replaced by their values (``if``/``while``/``for``: the condition)."""
    t = type(s)
    if t is P.Action or t is P.Internal or t is P.PlanGoal:
        return _value(s.term, env)
    if t is P.Achieve:
        return ("!!" if s.new else "!") + _value(s.literal, env)
    if t is P.AddBelief:
        return ("++" if s.new_focus else "+>" if s.where == "end" else "+") + _value(s.literal, env)
    if t in _STEP_MARKS:
        return ("--" if t is P.DelBelief and s.new_focus else _STEP_MARKS[t]) + _value(s.literal, env)
    if t is P.Check:
        return _value(s.formula, env)
    if t is P.If:
        return f"if ({_value(s.branches[0][0], env)})"
    if t is P.While or t is _WhileAgain:
        node = s if t is P.While else s.node
        return f"while ({_value(node.condition, env)})"
    if t is P.For or t is _ForNext:
        node = s if t is P.For else s.node
        return f"for ({_value(node.condition, env)})"
    return repr(s)


def _goal(it: Any) -> str | None:
    """The trigger of the intention's bottom intended means (what it pursues), or None."""
    return it.stack[0].trigger_text() if it is not None and it.stack else None


#: The hooks an agent (and its system) calls on ``agent.tracer``, each at one place in the engine.
HOOKS = ("created", "event", "plan", "no_plan", "step", "posted", "receive", "send", "failure", "dropped", "wait",
         "achieved", "printed")


class AslObserver:
    """What an agent tells its ``tracer``: every hook, doing nothing here (a subclass takes the ones it wants)."""

    def created(self, agent: Any) -> None:
        """A new agent of the system (``.create_agent``, or one loaded), its plans in, before its start."""

    def event(self, agent: Any, ev: Any) -> None:
        """The event taken this cycle."""

    def plan(self, agent: Any, ev_text: str, plan: P.Plan, env: dict, it: Any = None) -> None:
        """The plan chosen for an event (``ev_text``) and pushed on ``it``, with its bindings."""

    def no_plan(self, agent: Any, ev: Any, error: str) -> None:
        """No plan is relevant (``no_relevant``) or applicable (``no_applicable``) for ``ev``."""

    def step(self, agent: Any, it: Any, im: Any, s: Any) -> None:
        """A step about to run."""

    def posted(self, agent: Any, op: str, kind: str, lit: Any) -> None:
        """An event raised (a belief added or removed, ...)."""

    def receive(self, agent: Any, msg: Any) -> None:
        """A message taken from the mailbox."""

    def send(self, agent: Any, msg: Any) -> None:
        """A message sent."""

    def failure(self, agent: Any, it: Any, exc: Any, ev: Any = None) -> None:
        """The plan on top of ``it`` failed (``ev``: the goal's event, when the goal found no plan)."""

    def dropped(self, agent: Any, it: Any, reason: str) -> None:
        """An intention dropped."""

    def wait(self, agent: Any, it: Any, sus: Any) -> None:
        """An intention waits."""

    def achieved(self, agent: Any, lit: Any) -> None:
        """A goal achieved (``lit``, with its annotations): its plan ended (a ``-!g`` plan's too, R33), or ``.succeed_goal``."""

    def printed(self, agent: Any, text: str) -> None:
        """A line ``.print`` wrote (``text``, without ``[agent]``)."""


class AslObservers(AslObserver):
    """Several observers on one system: each hook is called on each, in order."""

    def __init__(self, observers: Iterable[AslObserver] = ()):
        self.observers = list(observers)


def _fan_out(name: str) -> Callable:
    def hook(self: AslObservers, *args: Any, **kw: Any) -> None:
        for observer in self.observers:
            getattr(observer, name)(*args, **kw)
    hook.__name__ = name
    hook.__doc__ = getattr(AslObserver, name).__doc__
    return hook


for _name in HOOKS:
    setattr(AslObservers, _name, _fan_out(_name))


class AslTracer(AslObserver):
    """Turns an agent's decisions into trace records and hands each to ``sinks`` (callables taking a dict)."""

    def __init__(self, sinks: Iterable[Callable[[dict], None]]):
        self.sinks = list(sinks)
        self._open: tuple[str, int] | None = None  # the (agent, cycle) whose `cycle` record was given
        self._ids: dict[int, int] = {}

    def _id(self, it: Any) -> int | None:
        """An intention's number in this trace, 1, 2, ... as they appear (the same in a replay, whatever ran before)."""
        if it is None:
            return None
        return self._ids.setdefault(it.id, len(self._ids) + 1)

    # ------------------------------------------------------------ records

    def _emit(self, agent: Any, kind: str, **fields: Any) -> None:
        key = (agent.name, agent.cycles)
        clock = agent.clock
        # A recording clock counts its readings: `peek` gives the time again without one (a trace changes nothing).
        now = round(getattr(clock, "peek", clock.now)(), 6)
        if key != self._open:
            self._open = key
            self._give({"agent": agent.name, "cycle": agent.cycles, "time": now, "kind": "cycle"})
        record = {"agent": agent.name, "cycle": agent.cycles, "time": now, "kind": kind}
        record.update(fields)
        self._give(record)

    def _give(self, record: dict) -> None:
        for sink in self.sinks:
            sink(record)

    # ------------------------------------------------------------ the hooks the agent calls

    def event(self, agent: Any, ev: Any) -> None:
        """The event taken this cycle."""
        self._emit(agent, "event", event=ev.text(), intention=self._id(ev.intention))

    def plan(self, agent: Any, ev_text: str, plan: P.Plan, env: dict, it: Any = None) -> None:
        """The plan chosen for an event (``ev_text``), with the bindings its trigger and context made."""
        self._emit(agent, "plan", plan=plan_head(plan), label=_label(plan), at=where(plan.span), **{"for": ev_text},
                   bindings=bindings_text(env), intention=self._id(it))

    def no_plan(self, agent: Any, ev: Any, error: str) -> None:
        """No plan is relevant (``no_relevant``) or applicable (``no_applicable``) for the event."""
        self._emit(agent, "no_plan", event=ev.text(), error=error)

    def step(self, agent: Any, it: Any, im: Any, s: Any) -> None:
        """A step about to run."""
        self._emit(agent, "step", step=step_text(s, im.env), at=where(getattr(s, "span", None)),
                   plan=_label(im.plan), intention=self._id(it))

    def posted(self, agent: Any, op: str, kind: str, lit: Any) -> None:
        """A belief was added or removed (the event it raises, whether a plan takes it or not)."""
        if kind == "belief":
            self._emit(agent, "belief_added" if op == "+" else "belief_removed", belief=to_text(lit))

    def receive(self, agent: Any, msg: Any) -> None:
        """A message taken from the mailbox."""
        self._emit(agent, "receive", id=msg.msg_id, **{"from": msg.sender}, to=msg.receiver,
                   message=f"{msg.performative} {to_text(msg.content)}", reply_to=msg.in_reply_to)

    def send(self, agent: Any, msg: Any) -> None:
        """A message sent (to another agent's mailbox)."""
        self._emit(agent, "send", id=msg.msg_id, **{"from": msg.sender}, to=msg.receiver,
                   message=f"{msg.performative} {to_text(msg.content)}", reply_to=msg.in_reply_to)

    def failure(self, agent: Any, it: Any, exc: Any, ev: Any = None) -> None:
        """The plan on top of ``it`` failed; what handles it (a ``-!g`` plan, or the drop) follows."""
        top = it.stack[-1] if it.stack else None
        self._emit(agent, "failure", error=exc.error, message=exc.msg or exc.error, at=where(exc.span),
                   goal=top.trigger_text() if top is not None else None, intention=self._id(it))

    def dropped(self, agent: Any, it: Any, reason: str) -> None:
        """An intention dropped: no failure plan took its failure, or ``.drop_intention`` and its kin."""
        self._emit(agent, "intentions_dropped", count=1, reason=reason, goal=_goal(it), intention=self._id(it))

    def wait(self, agent: Any, it: Any, sus: Any) -> None:
        """The intention waits (``.wait``, an ask's answer, ``.suspend``)."""
        until = round(sus.until, 6) if sus.until is not None else None
        top = it.stack[-1] if it.stack else None
        self._emit(agent, "wait", waiting_for=sus.what or None, until=until,
                   plan=_label(top.plan) if top is not None else None, intention=self._id(it))


def attach(system: Any, tracer: AslObserver | None) -> None:
    """Trace every agent of ``system`` (and those it creates later) with ``tracer``; None: trace no more."""
    system.tracer = tracer
    for agent in system.agents.values():
        agent.tracer = tracer


def observe(system: Any, observer: AslObserver) -> None:
    """Add ``observer`` to those of ``system`` (a tracer already there stays: both are called)."""
    now = system.tracer
    if now is None:
        attach(system, observer)
    elif isinstance(now, AslObservers):
        now.observers.append(observer)
    else:
        attach(system, AslObservers([now, observer]))


def unobserve(system: Any, observer: AslObserver) -> None:
    """Take ``observer`` off ``system`` (the others stay; with none left, the agents run untraced)."""
    now = system.tracer
    if now is observer:
        attach(system, None)
    elif isinstance(now, AslObservers) and observer in now.observers:
        now.observers.remove(observer)
        if len(now.observers) == 1:
            attach(system, now.observers[0])
