"""What each kind of body step is compiled to: templates of Python text, filled in by :mod:`.body`.

``{k}`` is the step's index, ``{args}`` its arguments as an expression of
the bindings ``b``; the other fields are named where they are used.
"""

from __future__ import annotations

from ...core import ir
from .source import indented

__all__ = ["WAIT", "ACTION", "ASYNC_ACTION", "SINGLETON_ADD", "TEMPLATES", "CANDIDATES", "OBSERVED", "APPLIES", "NO_PLAN"]


# What each kind of step is compiled to ({k}: the step's index; {args}: its
# arguments as an expression of the bindings ``b``).
ACTION = """\
a = {args}
if obs:
    eng._run_action(cur.plan.steps[{k}], a)
else:
    act = cur.plan.steps[{k}][4]  # this engine's instance
    act._args = a
    act._engine = eng
    act.execute()
"""


# R24, R25: the intention waits (it leaves IS): the engine's Waits._wait, then back to the engine.
WAIT = """\
eng._wait(cur, cur.plan.steps[{k}])  # R24
return {k} + 1 - pc
"""
ASYNC_ACTION = """\
eng._run_action(cur.plan.steps[{k}], {args})  # R19: an AsyncAction
"""


# A singleton's commonest update, unobserved: its instance of the same arity
# replaced by other hashable values. KnowledgeBase.add does the same (a
# REPLACED, in place, no event: R04), and so Engine._assert after it; every
# other case is theirs.
SINGLETON_ADD = """\
a = {args}
kb = eng.kb
old = kb._singletons.get({name})
if obs or old is None or len(old) != {arity} or old == a:
    eng._assert({name}, a, {kind})  # R04
    {stale}
else:
    bucket = {bucket}
    try:
        bucket[a] = a  # first, so that unhashable values change nothing
    except TypeError:
        eng._assert({name}, a, {kind})  # R04
        {stale}
    else:  # R04: replaced, no event (kb.KnowledgeBase.add)
        del bucket[old]
        kb._singletons[{name}] = a
"""


TEMPLATES = {
    ir.AddBelief: """\
eng._assert({name}, {args}, {kind})  # R04
""",
    # A retraction's commonest case, unobserved: a plain belief that is present, with no +b of
    # it waiting. Engine._retract does the same (the belief removed as KnowledgeBase.discard
    # removes it, its -b queued: R05), and every other case, an unhashable value included.
    ir.DelBelief: """\
a = {args}
kb = eng.kb
bucket = {bucket}
waiting = eng._pending_add.get({name})
try:
    gone = bucket and not obs and {name} not in kb._singletons and not (waiting and a in waiting) and a in bucket
except TypeError:
    gone = False
if gone:
    del bucket[a]
    kb._size -= 1
    eng._eq.append((DEL_SIGN, {name}, a, kb._kinds.get({name}, BELIEF)._value_, None))  # R05
else:
    gone = eng._retract({name}, a)  # R05
if gone and stack:
    eng._cancel_intentions({name}, a, cur)  # R09
""",
    ir.DropGoal: """\
eng._drop_goal({name}, {args})  # R11
return {k} + 1 - pc
""",
}


# A goal step (R10), in pieces: its candidates (the global stage's list
# found by the tuple it is stored under, kb.canonical) ...
CANDIDATES = """\
stage = eng.stage
plans = eng._cached_candidates  # read as an attribute, then called: CPython specialises that, not a method call of it
plans = plans({ckey} if stage is None else (ACHIEVE_SIGN, {name}, {arity}, stage))
if plans is None:
    plans = eng._library.candidates(ACHIEVE, {name}, {arity}, stage)
"""


# ... chosen by the engine when an observer is attached (PLAN / NO_PLAN) ...
OBSERVED = """\
chosen = eng._choose(plans, {name}, a, None, {goal})  # R10
if chosen is not None:
    stack.append(chosen)
    return {k} + 1 - pc
"""


# ... else here (Engine._choose unobserved, inline: the first candidate that
# applies, R02, R03; a guard that raises is reported and the plan skipped),
# in the body of a loop over the candidates ``p``.
APPLIES = """\
try:
    bound = p.applies  # (as above)
    bound = bound(kb, a)
except KeyboardInterrupt:
    raise
except BaseException as exc:  # noqa: BLE001 - R03, R12: the plan is skipped, reported
    eng._guard_raised(p, exc)
    continue
if bound is not None:
    chosen = NEW(INTENTION)  # Intention(p, bound, None, goal), without a call of __init__
    chosen.plan = p
    chosen.bindings = bound
    chosen.pc = 0
    chosen.trigger = None
    chosen.goal = {goal}
    stack.append(chosen)
    return {k} + 1 - pc
"""


NO_PLAN = "eng._no_plan_for_goal(cur.plan.steps[{k}], cur, a)\n"
TEMPLATES[ir.Achieve] = ("a = {args}\n" + CANDIDATES + "if obs:\n" + indented(OBSERVED, "    ")
                          + "else:  # Engine._choose unobserved, inline (below)\n    kb = eng.kb\n    for p in plans:\n"
                          + indented(APPLIES, "        ") + NO_PLAN)
