"""A plan whose last step achieves its own goal (docs/compile.md, "Tail calls"): its ``run`` as a loop."""

from __future__ import annotations

from ...core import ir
from ...core.ir import TriggerKind
from ..rules import uses_logic
from .context import leave_loops, write_context
from .source import Bound, PlanSource, dict_of, local_name, write_block
from .templates import APPLIES, CANDIDATES, NO_PLAN, OBSERVED

__all__ = ["write_tail_self", "hoisted_queries", "tail_self_call"]


def write_tail_self(src: PlanSource, plan: ir.Plan, known: Bound, ind: str, fields: dict) -> None:
    """The last step of a plan that achieves its own goal (:func:`tail_self_call`), a round of ``run``'s loop.

    The goal step of the templates above, but for the candidate that is this
    very plan: its context is written out here (``applies``' code, flat) and,
    when it holds, its intention is this one again (R07), its bindings laid
    over the old ones in place when their names are known (those of the
    context, then of the body's statements, as a fresh ``applies`` dict has
    them). The body's next round then runs in this call: ``pc`` less the
    body's length, so that each return still says how many steps this call
    ran. It returns where the engine would take over: after about 256 steps
    (the engine looks up between chunks of 256, R18, R21), or when halted
    (R16). Observed, or for any other candidate, it is the templates' goal
    step, which returns to the engine.

    R07 pops the intention before this step runs. Unobserved, nothing but
    this step's own code can see IS meanwhile, so it is popped (``up``: not
    yet) only before code that could: another candidate's ``applies``, a
    guard's own code, a report; when this plan applies again, the intention
    stays where it is, as a pop and a push of it would leave it. (The
    written-out context only compares values and reads the KB.)
    """
    w = src.lines.append
    n = len(plan.body)
    k = fields["k"]
    pop = "if up:\n    stack.pop()  # R07, before anything could see IS\n    up = False\n"
    w(f"{ind}a = {fields['args']}")
    w(f"{ind}if obs:")
    w(f"{ind}    stack.pop()  # R07: popped before its last step runs")
    w(f"{ind}    {fields['emit']}")
    write_block(w, ind + "    ", CANDIDATES + OBSERVED + NO_PLAN + "break\n", **fields)
    w(f"{ind}if not same:  # else the candidates and buckets looked up in the round before hold")
    write_block(w, ind + "    ", CANDIDATES, **fields)
    w(f"{ind}    kb = eng.kb")
    hoisted: dict = {}
    at_lookups = len(src.lines)
    w(f"{ind}up = True  # this intention is still on IS: R07's pop is put off (see codegen.tailcall.write_tail_self)")
    w(f"{ind}for p in plans:")
    i1 = ind + "    "
    w(f"{i1}if p is me:  # this plan again: its context (applies, written out) ...")
    i2 = i1 + "    "
    w(f"{i2}try:")
    at = len(src.lines)
    bound, _inner, loops = write_context(src, plan, "a", i2 + "    ", flat=True, before=pop, hoisted=hoisted)
    leave_loops(w, loops)
    if hoisted:
        src.lines[at_lookups:at_lookups] = [f"{ind}    buckets = kb._buckets"] + [
            f"{ind}    q{n} = buckets.get({src.const(key)})" for key, n in hoisted.items()]
    if all(line.lstrip().startswith("#") for line in src.lines[at:]):
        w(f"{i2}    pass")
    w(f"{i2}except KeyboardInterrupt:")
    write_block(w, i2 + "    ", pop + "raise\n")
    w(f"{i2}except BaseException as exc:  # noqa: BLE001 - R03, R12: the plan is skipped, reported")
    write_block(w, i2 + "    ", pop + "eng._guard_raised(p, exc)\ncontinue\n")
    src.comment(lambda: f"{i2}# ... holds: this intention again, with the new bindings (R07: IS as deep as before)")
    later = [t for t in dict.fromkeys(known.assigned) if t not in bound]
    if not known.opaque and (bound or later):
        w(f"{i2}if len(b) == {len(bound) + len(later)}:  # the bindings of the context, then of the statements")
        for name in bound:
            w(f"{i2}    b[{name!r}] = {local_name(name)}")
        for name in later:
            w(f"{i2}    del b[{name!r}]")
        w(f"{i2}else:")
        w(f"{i2}    b = cur.bindings = {dict_of(bound)}")
    else:
        w(f"{i2}b = cur.bindings = {dict_of(bound)}")
    w(f"{i2}cur.pc = 0")
    w(f"{i2}cur.trigger = None")
    w(f"{i2}cur.goal = {fields['goal']}")
    w(f"{i2}if not up:")
    w(f"{i2}    stack.append(cur)")
    w(f"{i2}same = up  # up: nothing but this code ran since the look-ups")
    w(f"{i2}if pc < -256 or eng._halted:")
    w(f"{i2}    return {k} + 1 - pc")
    w(f"{i2}pc -= {n}")
    w(f"{i2}break")
    write_block(w, i1, pop + APPLIES, **fields)
    w(f"{ind}else:")
    write_block(w, ind + "    ", pop + NO_PLAN + "break\n", **fields)


def hoisted_queries(plan: ir.Plan) -> dict:
    """``{bucket key: n}``: the buckets :func:`write_tail_self` looks up for ``plan``'s context (query ``n``)."""
    hoisted: dict = {}
    write_context(PlanSource(comments=False), plan, "a", "", flat=True, hoisted=hoisted)
    return hoisted


def tail_self_call(plan: ir.Plan) -> bool:
    """True when ``plan`` is a goal plan whose last step achieves a goal of its own trigger's name and arity.

    Its ``run`` is then a loop (:func:`write_tail_self`): a recursion such as W1's
    count runs on in one call, without returning to the engine each round.
    A plan whose context holds a rule query, a ``not`` or an ``|`` (R26, R27)
    takes the general path: their search runs guards, which the loop's
    put-off pop of R07 does not expect.
    """
    t = plan.trigger
    last = plan.body[-1] if plan.body else None
    return (t.kind is TriggerKind.ACHIEVE and isinstance(last, ir.Achieve)
            and last.atom.name == t.atom.name and len(last.atom.args) == len(t.atom.args)
            and not uses_logic(plan.context)
            and not any(isinstance(step, ir.Wait) for step in plan.body))  # a wait returns to the engine (R24)

