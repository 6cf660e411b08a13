"""Jason's internal actions on goals and intentions: ``.desire``, ``.intend``, ``.drop_*``, ``.succeed_goal``, ``.suspend``, ``.resume``.

They register into :mod:`.actions`' tables (imported by :mod:`.mas`).
"""

from __future__ import annotations

from .actions import _context, _step
from .intentions import IntentionDropped, Suspend
from .terms import Struct, resolve
from .unify import unify

__all__: list[str] = []


def _goal_literals(agent, state: str):
    """(literal, intention) for each goal: ``desire``: every goal event and intended goal; ``intend``: intended ones
    (not suspended)."""
    out = []
    if state == "desire":  # Jason's desire: the events, the suspended ones, then every intention
        for ev in list(agent.events) + agent.suspended_events:
            if ev.kind == "achieve" and ev.op == "+":
                out.append((ev.literal, ev.intention))
    for it in agent.intentions():
        if state == "intend" and it.suspended_by_user:  # Jason's intend leaves the suspended intentions out
            continue
        for im in it.stack:
            if im.kind == "achieve" and im.op == "+":
                out.append((resolve(im.literal, im.env), it))
    return out


def _goals_unifying(agent, state: str, pattern, env):
    for lit, _ in _goal_literals(agent, state):
        e = unify(pattern, lit, env)
        if e is not None:
            yield e


@_context(".desire")
def _desire(agent, args, env):
    """``.desire(G)``: G is a goal posted or pursued."""
    yield from _goals_unifying(agent, "desire", args[0], env)


@_context(".intend")
def _intend(agent, args, env):
    """``.intend(G)``: G is a goal an intention pursues."""
    yield from _goals_unifying(agent, "intend", args[0], env)


@_step(".drop_desire")
def _drop_desire(agent, it, im, args, env):
    """``.drop_desire(G)``: drops the events ``+!G`` pending and the intentions pursuing a goal G unifies with."""
    pattern = resolve(args[0], env)
    for ev in list(agent.events):
        if ev.kind == "achieve" and ev.op == "+" and unify(pattern, ev.literal, {}) is not None:
            agent.events.remove(ev)
    _drop_intentions(agent, pattern, it)


@_step(".drop_intention")
def _drop_intention(agent, it, im, args, env):
    """``.drop_intention(G)``: the intentions pursuing G go; with no argument, this one."""
    if not args:
        agent.drop_intention(it)
        raise IntentionDropped()
    _drop_intentions(agent, resolve(args[0], env), it)


def _drop_intentions(agent, pattern, current) -> None:
    for other in agent.intentions():
        for frame in other.stack:
            if frame.kind == "achieve" and frame.op == "+" and unify(pattern, resolve(frame.literal, frame.env), {}) is not None:
                agent.drop_intention(other)
                if other is current:
                    raise IntentionDropped()
                break


@_step(".drop_all_desires")
def _drop_all_desires(agent, it, im, args, env):
    """``.drop_all_desires``: drops every pending event and every intention but this one."""
    agent.events.clear()
    for other in agent.intentions():
        if other is not it:
            agent.drop_intention(other)


@_step(".drop_all_events")
def _drop_all_events(agent, it, im, args, env):
    """Every event goes; the intentions that waited for one go with it."""
    for ev in list(agent.events):
        agent.events.remove(ev)
        if ev.intention is not None and ev.intention is not it:
            agent.drop_intention(ev.intention)


@_step(".drop_all_intentions")
def _drop_all_intentions(agent, it, im, args, env):
    """Every intention goes, this one too (its plan ends here)."""
    for other in agent.intentions():
        if other is not it:
            agent.drop_intention(other)
    for frame in it.stack:
        frame.todo.clear()


@_step(".succeed_goal")
def _succeed_goal(agent, it, im, args, env):
    """``.succeed_goal(G)``: G ends as if achieved (Jason's succeed_goal.drop): its event goes, or its intended
    means and those above it; the intention below goes on after the ``!G`` step."""
    pattern = resolve(args[0], env)
    for ev in list(agent.events):
        other = ev.intention
        if other is not None and _pursues(other, pattern):
            continue  # the intention's own goal: dropped below
        if ev.op == "+" and ev.kind == "achieve" and unify(pattern, ev.literal, {}) is not None:
            agent.events.remove(ev)
            _achieved(agent, ev.literal)
            if other is not None and other.stack:  # the !G step that posted it is done
                other.stack[-1].todo.pop()
                agent.clear(other)
    for other in agent.intentions():
        k = _lowest_goal(other, pattern)
        if k is None:
            continue
        frame = other.stack[k]
        del other.stack[k:]
        _achieved(agent, resolve(frame.literal, frame.env))
        if other is it:
            if it.stack:  # this step's intention: its own !G step is done too (step() clears it after)
                it.stack[-1].todo.pop()
            continue
        agent.detach(other)
        if other.stack:
            other.stack[-1].todo.pop()
            agent.clear(other)


def _pursues(it, pattern) -> bool:
    return _lowest_goal(it, pattern) is not None


def _lowest_goal(it, pattern):
    """The place in the stack of the lowest intended means for goal ``pattern`` (Jason's dropGoal takes all)."""
    for k, frame in enumerate(it.stack):
        if frame.kind == "achieve" and frame.op == "+" and unify(pattern, resolve(frame.literal, frame.env), {}) is not None:
            return k
    return None


def _achieved(agent, lit) -> None:
    if agent.tracer is not None:
        agent.tracer.achieved(agent, lit)
    agent.goal_state(lit, "achieved")
    agent.goal_state(lit, "finished")


@_step(".suspend")
def _suspend_goal(agent, it, im, args, env):
    """``.suspend(G)``: the intentions pursuing G, and G's events, wait for ``.resume(G)`` (Jason's suspend);
    with no argument, this intention. Their goals' state: ``suspended[reason(suspend_ia)]``."""
    if not args:
        it.suspended_by_user = True
        raise Suspend(what="suspended")
    pattern = resolve(args[0], env)
    for other in list(agent.waiting):  # waiting already (.wait, an answer): suspended as well, where they are
        if other is not it and _pursues(other, pattern):
            other.suspended_by_user = True
            agent.goal_state(pattern, "suspended", _SUSPEND_IA)
    for other in list(agent.running):
        if other is not it and _pursues(other, pattern):
            other.suspended_by_user = True
            agent.running.remove(other)
            agent.waiting.append(other)
            other.waiting = Suspend(what="suspended")
            _top_state(agent, other, "suspended", _SUSPEND_IA)
    self_too = _pursues(it, pattern)
    for ev in list(agent.events):
        other = ev.intention
        if (ev.op == "+" and ev.kind == "achieve" and unify(pattern, ev.literal, {}) is not None) or (
                other is not None and _pursues(other, pattern)):
            agent.events.remove(ev)
            agent.suspended_events.append(ev)
            if other is not None:
                other.suspended_by_user = True
            if ev.op == "+" and ev.kind == "achieve":
                agent.goal_state(ev.literal, "suspended", _SUSPEND_IA)
    if self_too:
        it.suspended_by_user = True
        raise Suspend(what="suspended")


@_step(".resume")
def _resume(agent, it, im, args, env):
    """``.resume(G)``: what ``.suspend(G)`` suspended goes on: ``resumed[reason(resume_ia)]``; an intention
    that waits for something else too (a ``.wait``) waits on; a suspended event is queued again (``pending``)."""
    pattern = resolve(args[0], env)
    for other in list(agent.waiting):
        if other.suspended_by_user and _pursues(other, pattern):
            other.suspended_by_user = False
            _top_state(agent, other, "resumed", _RESUME_IA)
            sus = other.waiting
            if sus is not None and sus.what == "suspended" and sus.until is None and sus.pattern is None \
                    and sus.reply is None and sus.condition is None:  # suspended by .suspend only
                other.waiting = None
                agent.waiting.remove(other)
                _top_state(agent, other, "executing", "")
                agent.clear(other)
            else:
                _top_state(agent, other, "waiting", _wait_reason(other))
    for ev in list(agent.suspended_events):
        other = ev.intention
        if (ev.op == "+" and ev.kind == "achieve" and unify(pattern, ev.literal, {}) is not None) or (
                other is not None and _pursues(other, pattern)):
            agent.suspended_events.remove(ev)
            if other is None:
                agent.goal_state(ev.literal, "resumed", _RESUME_IA)
            else:
                other.suspended_by_user = False
                _top_state(agent, other, "resumed", _RESUME_IA)
            agent.events.append(ev)
            if ev.op == "+" and ev.kind == "achieve":
                agent.goal_state(ev.literal, "pending")


_SUSPEND_IA = Struct("suspend_ia")
_RESUME_IA = Struct("resume_ia")


def _top_state(agent, it, state: str, reason) -> None:
    """A state of the goal on top of ``it`` (Jason's intention listeners look at its top means only)."""
    top = it.stack[-1] if it.stack else None
    if top is not None and top.op == "+" and top.kind == "achieve":
        agent.goal_state(resolve(top.literal, top.env), state, reason)


def _wait_reason(it):
    """Why ``it`` waits, as Jason says it: ``wait(Id)[time(Ms)]`` inside a ``.wait(Ms)``, else ``""``."""
    ms = getattr(it.waiting, "ms", None)
    return Struct("wait", (it.id,), (Struct("time", (ms,)),)) if ms is not None else ""
