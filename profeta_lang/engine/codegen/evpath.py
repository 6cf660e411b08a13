"""A program's event path (docs/compile.md, "The event path"): run()'s cycles written out for its plans and one stage.

The engine's cycle (``Engine._cycle``) and the loop of :meth:`Engine.run`
around it (``RunLoop._run_cycles``) are general: each step of R01 is a call,
each event is looked up by its key, each chosen plan goes through
``_choose``. This module writes, for one plan library and one stage, the
same loop as Python source in which what the program has is known: the
triggers it reacts to are tests on the event's name, the candidates of each
are constants, a plan with no context and a trigger of distinct variables
is chosen by building its bindings, and the commonest input (a plain
belief asserted from outside, R15) and event (a ``-b`` or ``+b`` that no
plan of the stage handles) are written out. A cycle runs this way only
while nothing it leaves out is there: an observer, a timer, a sensor, an
intention that waits or whose wait ended, held reports, another stage, or a
changed library (the guard at the top of each cycle); every other cycle is
``Engine._cycle`` itself, and every case the written-out code does not
cover (a peer's message, a reactor, a ``+b`` to unregister the rare way,
a goal with no plan, input other than a plain ``+b``) calls the engine's
general step for it, as the plans' inline forms do.

``make_event_path(C)`` returns ``cycles(eng, idle_stop)``: up to 256 cycles of an
unbounded ``run()``, and why it must return (an outcome) or None to go on.
The source depends on the program's shape only (its constants are in
``C``), so programs of one shape share its code (:func:`build_event_path`).
"""

from __future__ import annotations

import types
from typing import Any

from ...core import ir
from ...core.ir import TriggerKind
from ..queues import Q_ACHIEVE, Q_ADD, Q_DEL
from ...core.terms import Var
from ..rules import uses_logic
from .source import PlanSource, var_names, where

__all__ = ["event_path_source", "event_paths_text", "build_event_path", "MAX_WRITTEN"]

#: At most this many triggers of each sign get a test of their own; the others take the general step.
MAX_WRITTEN = 12

_SIGNS = ((TriggerKind.ADD, "+"), (TriggerKind.DEL, "-"), (TriggerKind.ACHIEVE, ""))


def _simple(plan: ir.Plan) -> bool:
    """No context, a trigger of distinct variables: its bindings are the event's values, no test made."""
    args = plan.trigger.atom.args
    return not plan.context and all(type(a) is Var and a.name != "_" for a in args) and len(var_names(args)) == len(args)


def _no_user_code(plans: list) -> bool:
    """Their ``applies`` run no guard (nor a rule's, R26, R27): choosing cannot change what the path assumed."""
    return not any(uses_logic(c.plan.context) or any(isinstance(item, ir.Guard) for item in c.plan.context)
                   for c in plans)


def _keys(library: Any, stage: str | None) -> dict:
    """``{sign: [(name, arity, candidates)]}``: the triggers with candidates in ``stage``, in program order."""
    out: dict = {kind._value_: [] for kind, _ in _SIGNS}
    for (kind, name, arity) in library._index:
        if kind._value_ not in out:
            continue  # (a -!g failure plan is chosen by recovery, never taken from EQ)
        plans = library.candidates(kind, name, arity, stage)
        if plans:
            out[kind._value_].append((name, arity, plans))
    return out


def event_path_source(library: Any, stage: str | None, comments: bool = True) -> PlanSource:
    """The event path's module for ``library``'s plans in ``stage`` (see the module docstring)."""
    src = PlanSource(comments)
    w = src.lines.append
    keys = _keys(library, stage)
    count = len(library)
    src.comment(lambda: f"# the event path: {count} plan{'s' if count != 1 else ''}, stage {stage!r}"
                        " (engine/codegen/evpath.py; docs/compile.md)")
    w("def make_event_path(C):")
    unpack_at = len(src.lines)
    w("")
    mine = src.const(library.evpaths, lambda: "the library's event paths (a new table when its plans change)")
    stage_c = src.const(stage, lambda: f"the stage, {stage!r}")
    w("    def cycles(eng, idle_stop):")
    w("        inbox = eng._inbox")
    w("        eq = eng._eq")
    w("        stack = eng._is")
    w("        pending = eng._pending_add")
    w("        budget = 256")
    w("        slow = False  # the general input step ran this cycle: the event is taken the general way too")
    w("        while budget:  # RunLoop._run_cycles, unbounded")
    w("            budget -= 1")
    w("            if eng._halted:")
    w("                return HALTED")
    w("            if eng._stopping:")
    w("                return STOPPED")
    src.comment(lambda: "            # the guard: nothing this path leaves out is there (else the cycle is Engine._cycle)")
    w("            if (eng._observers or eng._timers or eng._sensors or eng._async_sensors or eng._ready is not None")
    w(f"                    or eng._reports_held or eng._awaited_events is not None or eng.stage is not {stage_c}")
    w(f"                    or eng._library.evpaths is not {mine} or eng._from_actions):")
    w("                started = eng.clock.now() if eng._sensors else 0.0")
    w("                eng._cycle()")
    w("            else:")
    w("                started = 0.0")
    w("                eng.cycle += 1")
    src.comment(lambda: "                # R15: the input, a plain belief asserted from outside written out (Inputs._apply_external_input)")
    w("                if inbox:")
    w("                    left = len(inbox)")
    w("                    kb = eng.kb")
    w("                    while left:")
    w("                        item = inbox[0]")
    w("                        if item[0] is not ADD_SIGN or item[3] is not BELIEF_VALUE:")
    w("                            eng._apply_external_input(left)  # the rest, the general way")
    w("                            slow = True")
    w("                            break")
    w("                        inbox.popleft()")
    w("                        left -= 1")
    w("                        name = item[1]")
    w("                        args = item[2]")
    src.comment(lambda: "                        # R04: Beliefs._assert and KnowledgeBase.add of a plain belief")
    w("                        bucket = kb._buckets.get((name, len(args)))")
    w("                        try:")
    w("                            if bucket is None or args in bucket:")
    w("                                raise TypeError  # a new bucket, or present already: the general way")
    w("                        except TypeError:  # (or unhashable values)")
    w("                            eng._assert(name, args, BELIEF, item)")
    w("                            continue")
    w("                        bucket[args] = args")
    w("                        kb._kinds[name] = BELIEF")
    w("                        kb._size += 1")
    w("                        eq.append(item)")
    w("                        waiting = pending.get(name)")
    w("                        if waiting is None:")
    w("                            waiting = pending[name] = {}")
    w("                        other = waiting.setdefault(args, item)")
    w("                        if other is not item:  # a singleton's earlier +b of these values still waits")
    w("                            waiting[args] = (other if type(other) is list else [other]) + [item]")
    w("                    else:")
    w("                        if eng._room_wanted:  # a producer waits for room (Inputs._wait_for_room)")
    w("                            eng._room_wanted = False")
    w("                            eng._room.set()")
    src.comment(lambda: "                # R01 (2): one event (Selection._take_event), this program's triggers written out")
    w("                if slow:  # (it may have changed what the guard saw)")
    w("                    slow = False")
    w("                    if eq:")
    w("                        eng._take_event()")
    w("                elif eq:")
    w("                    item = eq[0]")
    w("                    sign = item[0]")
    w("                    name = item[1]")
    w("                    args = item[2]")
    _write_dispatch(src, keys, "                    ")
    src.comment(lambda: "                # R01 (3): the intentions, the first run of Intentions._run_steps written out")
    w("                if stack:")
    w("                    cur = stack[-1]")
    w("                    run = cur.plan.run")
    w("                    n = run(eng, cur)")
    w("                    if eng._halted:  # R16")
    w("                        stack.clear()")
    w("                        if eng._observers:")
    w("                            eng._emit(HALT)")
    w("                    elif stack and eng._run_steps(256 - n) and stack:")
    w("                        eng._run_intentions()")
    w("                if eng._ready is not None:  # R24")
    w("                    eng._resume_ready()")
    w("                if eng._reports_held:")
    w("                    eng._sum_up_held()")
    w("            if eq or inbox or eng._stopping:")
    w("                continue")
    w("            if eng._halted:")
    w("                return HALTED")
    src.comment(lambda: "            # RunLoop.idle written out: EQ and the input queue are empty here")
    w("            if (idle_stop and not (eng._sensors or eng._async_sensors) and not stack and eng._async_pending == 0")
    w("                    and eng._ready is None and (not eng._timers or eng._no_live_timers())):")
    w("                return IDLE")
    w("            eng._idle_wait(started, None, None, False, idle_stop)")
    w("        return None")
    w("    return cycles")
    names = ", ".join(f"c{i}" for i in range(len(src.consts)))
    src.lines[unpack_at] = f"    ({names},) = C" if src.consts else "    () = C"
    return src


def event_paths_text(library: Any) -> str:
    """``profeta compile --show``'s part: the event path of ``library``'s plans in each stage (None first)."""
    parts = []
    for stage in (None, *library.stages()):
        parts.append(f"# ---- the event path, stage {stage!r}\n" + event_path_source(library, stage).text())
    return "\n".join(parts)


def _write_dispatch(src: PlanSource, keys: dict, ind: str) -> None:
    """The event at the head of EQ taken: a test for each trigger of the stage, in program order, then the rest."""
    w = src.lines.append
    first = True
    for kind, mark in _SIGNS:
        sign = kind._value_
        sign_c = {Q_ADD: "ADD_SIGN", Q_DEL: "DEL_SIGN", Q_ACHIEVE: "ACHIEVE_SIGN"}[sign]
        written = keys[sign][:MAX_WRITTEN]
        if kind is TriggerKind.ACHIEVE and not keys[sign]:
            w(f"{ind}else:  # a goal, no plan of this stage: its warning (R10), or a peer's (R23)")
            w(f"{ind}    eng._take_event()")
            continue
        if kind is TriggerKind.ACHIEVE:
            w(f"{ind}else:  # a goal")
        else:
            w(f"{ind}{'if' if first else 'elif'} sign is {sign_c}:")
        first = False
        i2 = ind + "    "
        w(f"{i2}if item[4] is not None:  # raised by a peer's message: source(Sender) holds while choosing (R23)")
        w(f"{i2}    eng._take_event()")
        for name, arity, plans in written:
            label = lambda name=name, arity=arity, plans=plans: (
                f"{mark}{name}/{arity}: {len(plans)} plan{'s' if len(plans) != 1 else ''}, "
                + "; ".join(where(c.plan.span) for c in plans))
            src.comment(lambda label=label: f"{i2}# {label()}")
            w(f"{i2}elif name == {src.const(name)} and len(args) == {arity}:")
            _write_take(src, kind, name, arity, plans, i2 + "    ")
        rest = keys[sign][MAX_WRITTEN:]
        if rest:
            handled = src.const(frozenset((name, arity) for name, arity, _ in rest),
                                lambda: f"the {len(rest)} other triggers of this sign with plans")
            w(f"{i2}elif (name, len(args)) in {handled}:")
            w(f"{i2}    eng._take_event()")
        if kind is TriggerKind.ADD:
            w(f"{i2}elif item[3] is REACTOR_VALUE:  # R06: removed once taken")
            w(f"{i2}    eng._take_event()")
            w(f"{i2}else:  # no plan of this stage: taken and dropped (R05: unless a -b cancelled it)")
            w(f"{i2}    eq.popleft()")
            w(f"{i2}    waiting = pending[name]")
            w(f"{i2}    try:")
            w(f"{i2}        other = waiting.pop(args, None)")
            w(f"{i2}    except TypeError:  # unhashable values: the general way")
            w(f"{i2}        eq.appendleft(item)")
            w(f"{i2}        eng._take_event()")
            w(f"{i2}    else:")
            w(f"{i2}        if other is not item:")
            w(f"{i2}            if other is not None:  # a singleton's +b of these values waits too: the general way")
            w(f"{i2}                waiting[args] = other")
            w(f"{i2}                eq.appendleft(item)")
            w(f"{i2}            eng._take_event()  # (cancelled: the next event is this cycle's)")
        elif kind is TriggerKind.DEL:
            w(f"{i2}else:  # no plan of this stage: taken and dropped")
            w(f"{i2}    eq.popleft()")
        else:
            w(f"{i2}else:  # no plan: its warning (R10)")
            w(f"{i2}    eng._take_event()")


def _write_take(src: PlanSource, kind: TriggerKind, name: str, arity: int, plans: list, ind: str) -> None:
    """Take the event (its R05 registration first, for a ``+b``) and choose among ``plans`` (R02, R03)."""
    w = src.lines.append
    w(f"{ind}eq.popleft()")
    if kind is TriggerKind.ADD:
        w(f"{ind}waiting = pending[name]")
        w(f"{ind}try:")
        w(f"{ind}    other = waiting.pop(args, None)")
        w(f"{ind}except TypeError:  # unhashable values: the general way")
        w(f"{ind}    other = False")
        w(f"{ind}if other is not item:")
        w(f"{ind}    if other is False:")
        w(f"{ind}        eq.appendleft(item)")
        w(f"{ind}    elif other is not None:  # a singleton's +b of these values waits too: the general way")
        w(f"{ind}        waiting[args] = other")
        w(f"{ind}        eq.appendleft(item)")
        w(f"{ind}    eng._take_event()  # (cancelled by a -b, R05: the next event is this cycle's)")
        w(f"{ind}else:")
        ind += "    "
    goal = "(name, args)" if kind is TriggerKind.ACHIEVE else "None"
    trigger = "item"
    cands = src.const(plans, lambda: f"the candidates of {name}/{arity}")
    if len(plans) == 1 and _simple(plans[0].plan):
        plan = plans[0]
        src.comment(lambda: f"{ind}# R02: {plan.plan.trigger} applies; no context (R03)")
        names = var_names(plan.plan.trigger.atom.args)
        w(f"{ind}cur = NEW(INTENTION)  # Intention(plan, bindings, item, goal), without a call of __init__")
        w(f"{ind}cur.plan = {src.const(plan, lambda: f'the plan at {where(plan.plan.span)}')}")
        w(f"{ind}cur.bindings = {{{', '.join(f'{n!r}: args[{i}]' for i, n in enumerate(names))}}}")
        w(f"{ind}cur.pc = 0")
        w(f"{ind}cur.trigger = {trigger}")
        w(f"{ind}cur.goal = {goal}")
        w(f"{ind}stack.append(cur)")
        chosen_always = True
    elif _no_user_code(plans):
        src.comment(lambda: f"{ind}# R02, R03: the first candidate that applies (Selection._choose, unobserved)")
        w(f"{ind}kb = eng.kb")
        w(f"{ind}cur = None")
        w(f"{ind}for p in {cands}:")
        w(f"{ind}    bound = p.applies")
        w(f"{ind}    try:")
        w(f"{ind}        bound = bound(kb, args)")
        w(f"{ind}    except KeyboardInterrupt:")
        w(f"{ind}        raise")
        w(f"{ind}    except BaseException as exc:  # noqa: BLE001 - R03, R12: skipped, reported")
        w(f"{ind}        eng._guard_raised(p, exc)")
        w(f"{ind}        continue")
        w(f"{ind}    if bound is not None:")
        w(f"{ind}        cur = NEW(INTENTION)")
        w(f"{ind}        cur.plan = p")
        w(f"{ind}        cur.bindings = bound")
        w(f"{ind}        cur.pc = 0")
        w(f"{ind}        cur.trigger = {trigger}")
        w(f"{ind}        cur.goal = {goal}")
        w(f"{ind}        stack.append(cur)")
        w(f"{ind}        break")
        chosen_always = False
    else:
        src.comment(lambda: f"{ind}# R02, R03: a guard or a rule in a context: Selection._choose itself")
        w(f"{ind}cur = eng._choose({cands}, name, args, {trigger}, {goal})")
        w(f"{ind}if cur is not None:")
        w(f"{ind}    stack.append(cur)")
        chosen_always = False
    if kind is TriggerKind.ADD:
        w(f"{ind}if item[3] is REACTOR_VALUE:  # R06: removed once chosen")
        w(f"{ind}    eng._reactor_taken(name, args)")
    elif kind is TriggerKind.ACHIEVE and not chosen_always:
        w(f"{ind}if cur is None:  # no applicable plan (R10)")
        w(f"{ind}    eng._goal_unhandled(name, args)")


# Names the event path's module reads as globals (beside the plans' own: build._GLOBALS).
def _globals(base: dict, outcomes: tuple, halt: Any) -> dict:
    from ..queues import Intention, Q_REACTOR
    halted, stopped, idle = outcomes
    return {**base, "HALTED": halted, "STOPPED": stopped, "IDLE": idle, "HALT": halt, "INTENTION": Intention,
            "ADD_SIGN": Q_ADD, "DEL_SIGN": Q_DEL, "BELIEF_VALUE": ir.BeliefKind.BELIEF._value_,
            "REACTOR_VALUE": Q_REACTOR}


_CODE: dict[str, types.CodeType] = {}
_CODE_MAX = 5_000


def build_event_path(library: Any, stage: str | None, outcomes: tuple, halt: Any) -> Any:
    """``cycles(eng, idle_stop)`` for ``library`` in ``stage``: its module generated, compiled (or found) and made."""
    from .build import GENERATED_FILE, _GLOBALS
    src = event_path_source(library, stage, comments=False)
    text = src.code()
    code = _CODE.get(text)
    if code is None:
        if len(_CODE) >= _CODE_MAX:
            _CODE.clear()
        module = compile(text, GENERATED_FILE, "exec")
        code = _CODE[text] = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    make = types.FunctionType(code, _globals(_GLOBALS, outcomes, halt), "make_event_path")
    return make(tuple(src.consts))
