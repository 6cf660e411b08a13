"""W4 and W5: the cost of an event must not grow with the plan library or the KB.

W4: a library of ``plans`` plans with distinct triggers ``+e0(N)`` ..., the
same stream of events on the first ten triggers, each plan retracting its
belief. W5: a KB holding ``beliefs`` unrelated beliefs besides the ones
the context asks about; every event runs the same context query.
"""

from __future__ import annotations

from profeta_lang.core import ir
from profeta_lang.core.ir import BeliefKind, TriggerKind
from profeta_lang.core.terms import Var
from profeta_lang.engine import Engine
from profeta_lang.engine.pyexec import guard_from_source

from .common import clocked, quiet

_N = Var("N")
_V = Var("V")


def _plan(trigger: ir.Atom, context: tuple, body: tuple) -> ir.Plan:
    return ir.Plan(ir.Trigger(TriggerKind.ADD, trigger, BeliefKind.BELIEF), context, body)


def _feed(engine: Engine, events: list[ir.Atom], beliefs_left: int) -> float:
    def run() -> None:
        for atom in events:
            engine.assert_belief(atom, kind=BeliefKind.BELIEF)
        engine.run(stop_when_idle=True)

    seconds, _ = clocked(run)
    if len(engine.kb) != beliefs_left:
        raise AssertionError("events left unhandled")
    return seconds


def plans(n_events: int, n_plans: int) -> dict:
    """W4: ``n_events`` events on triggers e0..e9 with ``n_plans`` plans in the library."""
    engine = Engine(reporter=quiet)
    for k in range(n_plans):
        atom = ir.Atom(f"e{k}", (_N,))
        engine.add_plan(_plan(atom, (), (ir.DelBelief(atom, BeliefKind.BELIEF),)))
    events = [ir.Atom(f"e{i % 10}", (i,)) for i in range(n_events)]
    seconds = _feed(engine, events, 0)
    return {"seconds": seconds, "us_per_event": seconds / n_events * 1e6}


def beliefs(n_events: int, n_beliefs: int) -> dict:
    """W5: ``n_events`` events whose plan's context is ``limit(V) & V > 0`` over a KB of ``n_beliefs`` others."""
    engine = Engine(reporter=quiet)
    namespace: dict = {}
    atom = ir.Atom("e", (_N,))
    context = (
        ir.BeliefQuery(ir.Atom("limit", (_V,))),
        ir.BeliefQuery(ir.Atom("flag", ("on",))),
        guard_from_source("V > 0", namespace),
    )
    trigger = ir.Trigger(TriggerKind.ADD, atom, BeliefKind.BELIEF)
    engine.add_plan(ir.Plan(trigger, context, (ir.DelBelief(atom, BeliefKind.BELIEF),), namespace=namespace))
    for k in range(n_beliefs):
        engine.kb.add(f"noise{k % 100}", (k,), BeliefKind.BELIEF)
    engine.kb.add("limit", (1,), BeliefKind.BELIEF)
    engine.kb.add("flag", ("on",), BeliefKind.BELIEF)
    events = [ir.Atom("e", (i,)) for i in range(n_events)]
    seconds = _feed(engine, events, n_beliefs + 2)
    return {"seconds": seconds, "us_per_event": seconds / n_events * 1e6}
