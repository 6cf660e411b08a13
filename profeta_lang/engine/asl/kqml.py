"""Jason's default handling of messages: the plans of its ``kqmlPlans.asl``, as this engine runs them.

A message Jason does not take at once (see :meth:`.mas.AslSystem.handle_message`)
becomes the event ``+!kqml_received(Sender, Performative, Content, MsgId)``
(:class:`MessageEvent`). A plan of the agent's own that is relevant and
applicable takes it; else, when the event is selected, :func:`default_plan`
gives it an intention that stands for Jason's default plan: as many steps as
that plan has (the ones before the step that acts do nothing here), under
its label (``kqmlReceivedTellHow``, ...), ``[atomic]`` where Jason's is. So a
``tellHow`` adds its plan at its intention's second step, as in Jason, and
what the receiver does meanwhile comes in Jason's order.
"""

from __future__ import annotations

from typing import Any

from . import actions, meta
from . import program as P
from .intentions import IM, SRC_SELF, Event, Intention, add_source, with_source
from .solver import solve
from .stdlib import sort_key
from .stdlib.annots import nest_source
from .terms import PlanTerm, Struct, annot_list, resolve
from .text import plan_text
from .unify import unify

__all__ = ["AT_ONCE", "MessageEvent", "act", "answered_plans", "default_plan"]

#: The performatives Jason takes at once, a literal's, while the agent has no plan for ``+!kqml_received``.
AT_ONCE = frozenset(("tell", "achieve", "signal"))

#: Jason's default plan for each performative: its label, its steps before the one that acts, atomic or not.
_DEFAULTS = {
    "tell": ("kqmlReceivedTellStructure", 0, True), "untell": ("kqmlReceivedUnTell", 0, True),
    "achieve": ("kqmlReceivedAchieve", 0, False), "unachieve": ("kqmlReceivedUnAchieve", 0, True),
    "askOne": ("kqmlReceivedAskOne1d", 0, False), "askAll": ("kqmlReceivedAskAll2", 1, False),
    "tellHow": ("kqmlReceivedTellHow", 1, False), "untellHow": ("kqmlReceivedUnTellHow", 0, False),
    "askHow": ("kqmlReceivedAskHow", 2, False), "signal": ("kqmlReceivedSignal", 0, False),
}

# The steps of a default plan: their names cannot be written in a program (a space), so no program calls them.
_PASS = P.Internal(Struct("kqml step"))
_ACT = P.Internal(Struct("kqml act"))


class MessageEvent(Event):
    """``+!kqml_received(...)`` for a message, which it keeps for the default handling."""

    __slots__ = ("msg",)

    def __init__(self, literal: Struct, msg: Any):
        super().__init__("+", "achieve", literal)
        self.msg = msg


def default_plan(system: Any, agent: Any, ev: MessageEvent) -> None:
    """The intention of Jason's default plan for the message of ``ev`` (no plan of the agent's own took it)."""
    msg = ev.msg
    perf = msg.performative
    if perf == "askOne" and not _known(agent, msg.content):
        _ask_by_test(system, agent, ev)  # Jason's kqmlReceivedAskOne1c
        return
    label, before, atomic = _DEFAULTS.get(perf, ("kqmlError", 0, False))
    annots = (Struct("atomic"), SRC_SELF) if atomic else (SRC_SELF,)
    plan = P.Plan(P.Trigger("+", "achieve", ev.literal), None, (_PASS,) * before + (_ACT,), Struct(label, (), annots))
    _intend(system, agent, ev, plan)


def _intend(system: Any, agent: Any, ev: MessageEvent, plan: P.Plan) -> None:
    it = Intention()
    im = IM(plan, {}, ev.literal, "+", "achieve")
    im.reply_to = (ev.msg, system)  # the message the steps act on; a failure answers an ask with false
    it.stack.append(im)
    if agent.tracer is not None:
        agent.tracer.plan(agent, ev.text(), plan, {}, it)
    if im.atomic:
        agent._atomic = it  # (as handle_event does for a plan of the library)
    agent.running.append(it)


def _known(agent: Any, query: Any) -> bool:
    """An askOne a belief or a rule answers (Jason's kqmlReceivedAskOne1d applies)."""
    if type(query) is Struct and any(unify(query, bel, {}) is not None for bel in agent.bb.candidates(query.key)):
        return True
    return any(True for _ in solve(agent, query, {}))


def _ask_by_test(system: Any, agent: Any, ev: MessageEvent) -> None:
    """``?Content[source(Sender)]`` (a ``+?`` plan may answer), then ``.send(Sender, tell, Content, MsgId)``; when the
    test fails the asker gets ``false`` (Jason's ``-!kqml_received``: untell)."""
    msg = ev.msg
    query = msg.content
    sender = Struct(msg.sender)
    asked = nest_source(query, sender) if type(query) is Struct else query
    body = (_PASS, P.Test(asked), _PASS, P.Internal(Struct(".send", (sender, Struct("tell"), query, msg.msg_id))))
    _intend(system, agent, ev, P.Plan(P.Trigger("+", "achieve", ev.literal), None, body,
                                      Struct("kqmlReceivedAskOne1c", (), (SRC_SELF,))))


@actions._step("kqml step")
def _step_pass(agent, it, im, args, env):
    return None


@actions._step("kqml act")
def _step_act(agent, it, im, args, env):
    msg, system = im.reply_to
    act(system, agent, msg)


def act(system: Any, agent: Any, msg: Any) -> None:
    """What Jason's default plan for the message does (the step that acts)."""
    sender = Struct(msg.sender)
    perf = msg.performative
    content = msg.content
    if perf in ("tell", "untell"):
        for lit in content if type(content) is tuple else (content,):
            if type(lit) is not Struct:
                continue
            if perf == "tell":
                agent.add_belief(nest_source(lit, sender), None)
            else:
                agent.del_belief(add_source(lit, Struct("source", (sender,))), {})
    elif perf == "achieve":
        agent.post_goal(nest_source(content, sender) if type(content) is Struct else content)
    elif perf == "signal":  # a .pfa peer's reactor (R32): the event +b[source(S)], no belief kept
        if type(content) is Struct:
            agent.events.append(Event("+", "belief", nest_source(content, sender)))
    elif perf == "unachieve":
        actions.STEP[".drop_desire"](agent, None, None, (content,), {})
    elif perf in ("askOne", "askAll"):
        _reply_to_ask(system, agent, msg)
    elif perf == "tellHow":
        for p in content if type(content) is tuple else (content,):
            plan = actions._plan_of(agent, p)
            if plan is not None:
                agent.add_plan(_sourced(plan, None), source=sender, written=False)
    elif perf == "untellHow":
        for label in content if type(content) is tuple else (content,):
            if type(label) is Struct:
                agent.remove_plan(label.functor, sender)
    elif perf == "askHow":
        trig = system.parse_trigger(content) if type(content) is str and system.parse_trigger else (
            P.trigger_of(content.value) if type(content) is PlanTerm else None)
        plans = tuple(meta.plan_term(p) for p in meta.matching_plans(agent, trig)) if trig is not None else ()
        system._reply(agent, msg, "tellHow", plans)
    else:
        system.log(agent, f"unknown performative {perf} from {msg.sender}")


def _sourced(plan: P.Plan, source: Any) -> P.Plan:
    """The plan with the source annotations of its label taken off (Jason's ``.remove_source_annot``), and
    ``source(Source)`` put in their place when given (``Plan.addSource``)."""
    if plan.label is None:
        return plan
    kept = tuple(a for a in annot_list(plan.label.annots) if not (type(a) is Struct and a.functor == "source"))
    if source is not None:
        kept = tuple(sorted(kept + (Struct("source", (source,)),), key=sort_key))
    return P.Plan(plan.trigger, plan.context, plan.body, Struct(plan.label.functor, (), kept), plan.span, plan.source)


def answered_plans(plans: tuple, sender: Struct) -> tuple:
    """The plans an askHow's answer brings, each with ``source(Sender)`` in its label (Jason's ``resume`` of an ask)."""
    out = []
    for p in plans:
        if type(p) is PlanTerm and type(p.value) is P.Plan:
            plan = _sourced(p.value, sender)
            p = PlanTerm(plan, plan_text(plan))
        out.append(p)
    return tuple(out)


def _reply_to_ask(system: Any, agent: Any, msg: Any) -> None:
    """``askOne``: the first belief (with its annotations) or rule answer; else a ``+?`` plan's; else ``false``.
    ``askAll``: every answer."""
    query = msg.content
    if msg.performative == "askOne":
        if type(query) is Struct:
            for bel in agent.bb.candidates(query.key):
                if unify(query, bel, {}) is not None:
                    system._reply(agent, msg, "tell", bel)
                    return
        for env in solve(agent, query, {}):
            system._reply(agent, msg, "tell", resolve(query, env))
            return
        if type(query) is Struct and agent.has_relevant("+", "test", with_source(query, SRC_SELF)):
            _ask_by_test(system, agent, MessageEvent(
                Struct("kqml_received", (Struct(msg.sender), Struct("askOne"), query, Struct(msg.msg_id))), msg))
            return
        system._reply(agent, msg, "tell", Struct("false"))
        return
    if type(query) is Struct and not agent.rules.get(query.key):  # the beliefs themselves, annotations and all
        found = tuple(bel for bel in agent.bb.candidates(query.key) if unify(query, bel, {}) is not None)
    else:
        found = tuple(resolve(query, env) for env in solve(agent, query, {}))
    system._reply(agent, msg, "tell", found)
