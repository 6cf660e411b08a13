"""The plan library's trigger names: an event no plan of any stage reacts to is dropped without a key made.

``PlanLibrary.triggers`` lists, for each trigger kind, the names some plan
reacts to; the engine drops an unobserved event whose name is not there before
it looks up candidates (R02). These tests check that the table follows every
change of the library (add, copy on write, clear), and that what the engine
does with such events is what R02 says, observed or not.
"""

from __future__ import annotations

from profeta_lang import Belief, Goal, PlanCollector, VirtualClock, defining, stage
from profeta_lang.engine import Engine
from profeta_lang.engine.plans import PlanLibrary


class seen(Belief):
    pass


class noted(Belief):
    pass


class ping(Goal):
    pass


def _quiet(diagnostic: object) -> None:
    pass


def _engine() -> Engine:
    return Engine(VirtualClock(), reporter=_quiet)


def test_the_table_names_each_trigger_of_each_stage() -> None:
    col = PlanCollector()
    with defining(col):
        +seen("X") >> [+noted("X")]
        stage("late")
        -noted("X") >> []
        ping() >> []
        stage(None)
    library = PlanLibrary()
    for plan in col.program().plans:
        library.add(plan)
    assert library.triggers["+"] == {"seen"}
    assert library.triggers["-"] == {"noted"}  # a stage's plans count: the stage may be entered later
    assert library.triggers["!"] == {"ping"}
    assert library.triggers["-!"] == set()
    copy = library.copy()
    assert copy.triggers == library.triggers and copy.triggers["+"] is not library.triggers["+"]
    library.clear()
    assert all(not names for names in library.triggers.values())
    assert copy.triggers["+"] == {"seen"}  # the copy keeps its own


def test_r02_an_event_of_a_later_stage_is_handled_once_the_stage_is_entered() -> None:
    eng = _engine()
    with defining(eng):
        stage("late")
        -noted("X") >> [+seen("X")]
        stage(None)
    eng.assert_belief(noted(1))
    eng.run(stop_when_idle=True)
    eng.retract_belief(noted(1))  # no plan for -noted in the global stage: dropped
    eng.run(stop_when_idle=True)
    assert not eng.kb.contains("seen", (1,))
    eng.set_stage("late")
    eng.assert_belief(noted(2))
    eng.run(stop_when_idle=True)
    eng.retract_belief(noted(2))
    eng.run(stop_when_idle=True)
    assert eng.kb.contains("seen", (2,))


def test_r02_an_event_no_plan_reacts_to_is_dropped_and_a_later_plan_handles_the_next() -> None:
    col = PlanCollector()
    with defining(col):
        ping() >> [+seen(1)]
    program = col.program()
    a, b = _engine(), _engine()
    a.load(program)
    b.load(program)  # a and b share one library
    a.assert_belief(seen(0))
    a.run(stop_when_idle=True)
    assert a.kb.contains("seen", (0,)) and not a.kb.contains("noted", (0,))
    with defining(a):  # a copies the shared library: the copy must know the new trigger
        +seen("X") >> [+noted("X")]
    a.assert_belief(seen(2))
    a.run(stop_when_idle=True)
    assert a.kb.contains("noted", (2,))
    b.assert_belief(seen(2))  # b's library has no such plan
    b.run(stop_when_idle=True)
    assert not b.kb.contains("noted", (2,))


def test_r02_a_dropped_event_is_reported_the_same_observed_or_not() -> None:
    def run(observed: bool) -> tuple:
        eng = _engine()
        with defining(eng):
            +seen("X") >> [-seen("X")]
        trace: list = []
        if observed:
            eng.add_observer(trace.append)
        for i in range(3):
            eng.assert_belief(seen(i))
        eng.run(stop_when_idle=True)
        no_plan = [e for e in trace if e.kind.name == "NO_PLAN"]
        return eng.cycle, len(eng.kb), len(no_plan)

    plain, traced = run(False), run(True)
    assert plain[:2] == traced[:2] == (6, 0)  # +seen and -seen each take a cycle (R01)
    assert traced[2] == 3  # the three -seen, each reported with no plan


def test_r02_a_goal_with_no_plan_is_still_reported() -> None:
    got: list = []
    eng = Engine(VirtualClock(), reporter=got.append)
    with defining(eng):
        +seen("X") >> []
    eng.achieve(ping())
    eng.run(stop_when_idle=True)
    assert any("no applicable plan for goal ping()" in d.message for d in got)
