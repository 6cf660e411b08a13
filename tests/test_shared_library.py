"""Engines that load the same program share one plan library, and stay independent (W2).

The library is shared only when its plans call no action (each engine keeps
its own action instances); an engine that adds a plan gets a copy of its own
first, so no other engine ever sees that plan.
"""

from __future__ import annotations

import gc

from profeta_lang import Action, Belief, Goal, PlanCollector, VirtualClock, defining
from profeta_lang.core.gcpause import gc_paused
from profeta_lang.engine import Engine, RunResult


class hits(Belief):
    pass


class go(Goal):
    pass


class poke(Action):
    def execute(self) -> None:
        pass


def _program(with_action: bool = False):
    col = PlanCollector()
    with defining(col):
        go("N") >> ([poke(), +hits("N")] if with_action else [+hits("N")])
    return col.program()


def _hits(eng: Engine) -> list[tuple]:
    return sorted(f.args for f in eng.kb if f.name == "hits")


def _engine() -> Engine:
    return Engine(VirtualClock(), reporter=lambda d: None)


def test_engines_loading_one_program_share_its_library() -> None:
    program = _program()
    a, b = _engine(), _engine()
    a.load(program)
    b.load(program)
    assert a._library is b._library and a._library.shared
    assert a.plans == b.plans == program.plans
    for eng, n in ((a, 1), (b, 2)):
        eng.achieve(go(n))
        assert eng.run(stop_when_idle=True) is RunResult.IDLE
    assert _hits(a) == [(1,)] and _hits(b) == [(2,)]


def test_a_plan_added_to_one_engine_is_not_in_the_other() -> None:
    program = _program()
    a, b = _engine(), _engine()
    a.load(program)
    b.load(program)
    with defining(a):
        go("N") >> [+hits(100)]  # a second plan for go/1, on a only
    assert a._library is not b._library and not a._library.shared
    assert len(a.plans) == 2 and b.plans == program.plans
    with defining(a):
        +hits("N") >> [+hits(0)]  # a plan for a trigger b has no plan for
    a.achieve(go(1))
    b.achieve(go(1))
    a.run(stop_when_idle=True)
    b.run(stop_when_idle=True)
    assert _hits(b) == [(1,)]  # b never saw a's plans
    assert _hits(a) == [(0,), (1,)]  # a's own: the first go/1 plan, then +hits
    # A third engine loading the program still gets the shared, unchanged library.
    c = _engine()
    c.load(program)
    assert c._library is b._library and c.plans == program.plans


def test_plans_with_actions_stay_per_engine() -> None:
    program = _program(with_action=True)
    a, b = _engine(), _engine()
    a.load(program)
    b.load(program)
    assert a._library is not b._library
    assert a._library.compiled()[0].steps[0][4] is not b._library.compiled()[0].steps[0][4]


def test_an_engine_with_plans_loads_into_its_own_library() -> None:
    program = _program()
    a = _engine()
    with defining(a):
        go("N") >> [+hits(7)]
    a.load(program)
    assert not a._library.shared and len(a.plans) == 2
    b = _engine()
    b.load(program)
    assert b.plans == program.plans  # a's plan is not in the shared library


def test_the_belief_kinds_of_shared_plans_reach_each_engine() -> None:
    program = _program()
    engines = [_engine() for _ in range(3)]
    for eng in engines:
        eng.load(program)
    assert all(eng._kinds.get("hits") == engines[0]._kinds.get("hits") is not None for eng in engines)


def test_building_under_a_gc_pause_leaves_the_collector_on() -> None:
    program = _program()
    with gc_paused():
        engines = [_engine() for _ in range(50)]
        for eng in engines:
            eng.load(program)
    assert gc.isenabled()
    assert len({id(e._library) for e in engines}) == 1


def test_engines_of_one_program_share_one_kinds_table_until_one_changes_its_own() -> None:
    """R04: a kind given by a declaration or a plan of one engine never reaches another that shares its table."""
    from profeta_lang.core import ir
    from profeta_lang.core.ir import BeliefKind

    program = _program()
    a, b, c = _engine(), _engine(), _engine()
    for eng in (a, b, c):
        eng.load(program)
    assert a._kinds is b._kinds is c._kinds  # one table for the agents of a program (W2)
    assert a._kinds["hits"] is BeliefKind.BELIEF and a._kinds["start"] is BeliefKind.REACTOR
    with defining(a):  # a plan of a's own gives a kind: a copies the table first
        +hits("N") >> [+seen("N")]
    assert a._kinds is not b._kinds and a._kinds["seen"] is BeliefKind.BELIEF and "seen" not in b._kinds
    declared = ir.Program(declarations=(ir.Declaration("hits", ir.DeclKind.SINGLETON, 1),))
    b.load(declared)  # a declaration changes b's kinds only
    assert b._kinds["hits"] is BeliefKind.SINGLETON and c._kinds["hits"] is BeliefKind.BELIEF
    c.assert_belief(("hits", (1,)))
    c.assert_belief(("hits", (2,)))
    c.run(stop_when_idle=True)
    b.assert_belief(("hits", (1,)))
    b.assert_belief(("hits", (2,)))
    b.run(stop_when_idle=True)
    assert _hits(c) == [(1,), (2,)] and _hits(b) == [(2,)]  # b's hits is a singleton now (R04), c's is not


def test_an_engine_with_kinds_of_its_own_loads_a_shared_program_into_its_own_table() -> None:
    from profeta_lang.core import ir
    from profeta_lang.core.ir import BeliefKind

    shared = _program()
    declared = ir.Program(plans=shared.plans, declarations=(ir.Declaration("hits", ir.DeclKind.SINGLETON, 1),))
    a, b = _engine(), _engine()
    a.load(declared)
    b.load(shared)
    assert a._library is b._library and a._kinds is not b._kinds  # the plans shared, not the kinds
    assert a._kinds["hits"] is BeliefKind.SINGLETON  # the declaration wins over the plans' kind
    assert b._kinds["hits"] is BeliefKind.BELIEF


class seen(Belief):
    pass
