"""The event path (engine/codegen/evpath.py, docs/compile.md "The event path") changes no behaviour.

Each scenario runs twice on fresh engines, through the program's generated
event path (``RunLoop.event_paths`` True, the default) and through the
general cycle only (False, as ``PROFETA_EVENT_PATHS=0`` sets it), and must
give the same record: what its plans did and in which order, the
diagnostics, the beliefs left, the cycle count (one event a cycle, R01) and
the outcome. Every case the written-out code leaves to the engine is here: a
reactor (R06), a ``+b`` cancelled before it was taken (R05), a singleton, a
goal with no applicable plan (R10), a context and a guard (R03), a new stage
(R08), a plan added between runs, unhashable values, a halt (R16), a peer's
message (R23), an observer attached by a plan.
"""

from __future__ import annotations

import pytest

from profeta_lang import (
    Action,
    Belief,
    Engine,
    Goal,
    Reactor,
    SingletonBelief,
    VirtualClock,
    defining,
    halt,
    set_stage,
    stage,
)
from profeta_lang.agents.system import System
from profeta_lang.engine.codegen.evpath import MAX_WRITTEN, event_path_source
from profeta_lang.engine.loop import RunLoop

OUT: list = []


class seen(Action):
    def execute(self):
        OUT.append(tuple(self.args))


class watch(Action):
    def execute(self):
        eng = self.engine
        eng.add_observer(lambda ev: OUT.append(("trace", ev.kind.name)))


class e(Belief):
    pass


class f(Belief):
    pass


class pose(SingletonBelief):
    pass


class bump(Reactor):
    pass


class ping(Reactor):
    pass


class go(Goal):
    pass


class lost(Goal):
    pass


def _record(eng: Engine, diags: list, outcome) -> dict:
    return {"out": list(OUT), "diags": [d.message for d in diags], "kb": sorted(map(str, eng.kb)),
            "cycle": eng.cycle, "outcome": outcome, "events": [str(x) for x in eng.events()]}


def _both(scenario) -> dict:
    """``scenario(engine)``'s record through the event path and through the general cycle: they must agree.

    A scenario returns the outcome of its last run, or ``(engine, outcome)`` for another engine than the one given.
    """
    records = []
    for on in (True, False):
        OUT.clear()
        diags: list = []
        saved = RunLoop.event_paths
        RunLoop.event_paths = on
        try:
            eng = Engine(VirtualClock(), reporter=diags.append)
            outcome = scenario(eng)
            if type(outcome) is tuple:
                eng, outcome = outcome
            records.append(_record(eng, diags, outcome))
            if on:
                assert eng._library.evpaths, "the event path did not run"
        finally:
            RunLoop.event_paths = saved
    assert records[0] == records[1]
    return records[0]


def test_w3_shape_one_at_a_time_and_queued() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") >> [seen("N"), -e("N")]
        for i in range(5):
            eng.assert_belief(e(i))
            eng.run(stop_when_idle=True)
        for i in range(5, 300):
            eng.assert_belief(e(i))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert rec["out"] == [(i,) for i in range(300)] and rec["kb"] == []


def test_shared_library_plans_without_actions() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") >> ["OUT.append(N)", -e("N")]
            -e("N") >> ["OUT.append(-N)"]
        for i in range(40):
            eng.assert_belief(e(i))
        return eng.run(stop_when_idle=True)

    assert _both(scenario)["out"] == list(range(40)) + [-i for i in range(40)]


def test_r03_context_guard_and_second_candidate() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") / f("N") >> [seen("first", "N")]
            +e("N") / (lambda: N > 2) >> [seen("guard", "N")]  # noqa: F821
            +e("N") >> [seen("last", "N")]
            go("N") / f("N") >> [seen("go", "N")]
            go("N") / (lambda: N == 0) >> [seen("go zero", "N")]  # noqa: F821
        eng.assert_belief(f(1))
        for i in range(5):
            eng.assert_belief(e(i))
            eng.achieve(go(i))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert ("first", 1) in rec["out"] and ("guard", 3) in rec["out"] and ("last", 0) in rec["out"]
    assert any("no applicable plan for goal go(2)" in m for m in rec["diags"])


def test_r06_reactors_with_and_without_a_plan() -> None:
    def scenario(eng):
        with defining(eng):
            +bump("X") >> [seen("bump", "X")]
        for i in range(3):
            eng.assert_belief(bump(i))
            eng.assert_belief(ping(i))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert rec["kb"] == [] and rec["out"] == [("bump", 0), ("bump", 1), ("bump", 2)]


def test_r05_a_plus_b_cancelled_before_it_is_taken_and_singletons() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") >> [seen("e", "N")]
            +pose("X") >> [seen("pose", "X")]
        eng.assert_belief(e(1))
        eng.assert_belief(e(2))
        eng.retract_belief(e(1))  # applied in the same cycle: +e(1) is cancelled, no -e(1)
        eng.assert_belief(pose(1))
        eng.assert_belief(pose(2))
        eng.assert_belief(pose(1))
        eng.assert_belief(f(1))
        eng.assert_belief(f(1))  # present already: no second +f(1)
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert ("e", 1) not in rec["out"] and ("e", 2) in rec["out"]


def test_r10_goals_with_and_without_plans() -> None:
    def scenario(eng):
        with defining(eng):
            go("N") >> [seen("go", "N"), lost("N")]
        eng.achieve(go(1))
        eng.achieve(go(2))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert rec["out"] == [("go", 1), ("go", 2)]
    assert sum("no applicable plan" in m for m in rec["diags"]) >= 2


def test_r08_stages_and_a_plan_added_between_runs() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") >> [seen("global", "N")]
            go() >> [set_stage("two")]
            stage("two")
            +f("N") >> [seen("two", "N")]
            stage(None)
        eng.assert_belief(f(0))  # no plan in stage None
        eng.assert_belief(e(0))
        eng.achieve(go())
        eng.assert_belief(f(1))
        eng.run(stop_when_idle=True)
        with defining(eng):
            +e("N") / (lambda: N > 5) >> [seen("added", "N")]  # noqa: F821
        eng.assert_belief(e(9))
        eng.assert_belief(f(2))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert ("two", 1) in rec["out"] and ("two", 0) not in rec["out"] and ("global", 9) in rec["out"]


def test_unhashable_values_and_a_halt() -> None:
    def scenario(eng):
        with defining(eng):
            +e("N") >> [seen("e", "N"), -e("N")]
            +f("N") >> [halt(4)]
        eng.assert_belief(e([1, 2]))
        eng.assert_belief(e({"k": 1}))
        eng.assert_belief(f(0))
        eng.assert_belief(e(3))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert rec["outcome"].name == "HALTED" and ("e", 3) not in rec["out"]


def test_r23_a_peers_message_on_the_event_path() -> None:
    def scenario(eng):
        system = System()
        b = system.add(Engine(system.clock, name="b", reporter=lambda d: OUT.append(d.message)))
        a = system.add(Engine(system.clock, name="a", reporter=lambda d: OUT.append(d.message)))
        with defining(b):
            +e("N") >> [seen("from peer", "N")]
            +f("N") >> [seen("f", "N")]
        b.accept("tell", "e", 1)
        for i in range(3):
            a.send_message("b", "tell", "e", (i,))
            a.send_message("b", "tell", "f", (i,))  # not accepted: said so
        return b, b.run(stop_when_idle=True)

    rec = _both(scenario)
    assert [x for x in rec["out"] if type(x) is tuple] == [("from peer", 0), ("from peer", 1), ("from peer", 2)]
    assert sum(type(x) is str for x in rec["out"]) == 3  # the untold f(...): said, not applied


def test_an_observer_attached_by_a_plan_sees_the_next_cycles() -> None:
    def scenario(eng):
        with defining(eng):
            +e(0) >> [watch()]
            +e("N") >> [seen("e", "N")]
        for i in range(3):
            eng.assert_belief(e(i))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert ("trace", "PLAN") in rec["out"] and ("e", 2) in rec["out"]


def test_many_triggers_past_the_written_ones() -> None:
    names = [f"t{i}" for i in range(MAX_WRITTEN + 3)]
    kinds = {n: type(n, (Belief,), {}) for n in names}

    def scenario(eng):
        with defining(eng):
            for n in names:
                +kinds[n]("X") >> [seen(n, "X")]
        for n in names:
            eng.assert_belief(kinds[n](1))
        return eng.run(stop_when_idle=True)

    rec = _both(scenario)
    assert rec["out"] == [(n, 1) for n in names]


def test_the_source_names_its_triggers_and_compiles() -> None:
    eng = Engine(VirtualClock(), reporter=lambda d: None)
    with defining(eng):
        +e("N") >> [-e("N")]
        go("N") / f("N") >> []
    text = event_path_source(eng._library, None).text()
    assert "# +e/1: 1 plan" in text and "# go/1: 1 plan" in text and "def cycles(eng, idle_stop):" in text
    compile(text, "<event path>", "exec")


@pytest.mark.parametrize("value", ["0", "1"])
def test_the_environment_switch(value: str) -> None:
    import subprocess
    import sys

    code = "from profeta_lang.engine.loop import RunLoop; print(RunLoop.event_paths)"
    env = {"PROFETA_EVENT_PATHS": value, "PATH": "/usr/bin:/bin"}
    import os

    env["PYTHONPATH"] = os.environ.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == ("False" if value == "0" else "True")


def test_compile_show_prints_the_event_path_of_each_stage(tmp_path, capsys) -> None:
    from profeta_lang.cli import main

    path = tmp_path / "p.pfa"
    path.write_text('belief e/1\n+e("N") >> [ -e("N") ]\nstage("moving")\n+e("N") / (lambda: N > 1) >> []\n', encoding="utf-8")
    assert main(["compile", "--show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "# ---- the event path, stage None" in out and "# ---- the event path, stage 'moving'" in out
    assert f"# +e/1: 2 plans, {path}:2:1; {path}:4:1" in out
    assert out.rstrip().endswith("2 plans compiled to Python, 2 distinct modules")
    compile(out, "<shown>", "exec")  # what is shown is Python
