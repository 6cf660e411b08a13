"""The same program in .pfa and in the Python DSL: equal IR (spans aside) and the same trace."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from profeta_lang import Engine, Goal, Belief, Reactor, SingletonBelief, VirtualClock, defining, stage
from profeta_lang import PlanCollector, fail, halt, set_stage, show_line, start, wait_seconds
from profeta_lang.pfa import compile_text

PAPER = Path(__file__).parent / "data" / "pfa" / "paper"
sys.path.insert(0, str(PAPER))
import pfa_world as W  # noqa: E402  (the same module object the .pfa files import)


def _pfa(text: str, name: str = "prog.pfa"):
    result = compile_text(text, str(PAPER / name))
    assert result.program is not None, [str(d.headline()) for d in result.diagnostics]
    return result.program


def _dsl(build) -> PlanCollector:
    collector = PlanCollector()
    with defining(collector):
        build()
    return collector


def _trace(engine: Engine) -> list:
    out = []

    def project(value):
        if hasattr(value, "message") and hasattr(value, "severity"):
            return value.message
        return str(value)

    def observe(event):
        data = {k: project(v) for k, v in event.data.items() if k not in ("bindings",)}
        out.append((event.kind.value, event.cycle, tuple(sorted(data.items()))))

    engine.add_observer(observe)
    return out


def _run(program_or_plans, setup=None, inputs=(), cycles=60):
    diags = []
    eng = Engine(VirtualClock(), reporter=diags.append)
    trace = _trace(eng)
    if hasattr(program_or_plans, "plans") and hasattr(program_or_plans, "setup"):
        eng.load(program_or_plans)
    else:
        for plan in program_or_plans:
            eng.add_plan(plan)
        if setup:
            setup(eng)
    for when, fn in inputs:
        while eng.cycle < when:
            eng.step()
        fn(eng)
    eng.run(max_cycles=cycles, stop_when_idle=True, wall_timeout=10)
    return trace, [d.message for d in diags]


# ---------------------------------------------------------------- program A: recursion, guards, statements


class count_down(Goal):
    pass


class limit(Belief):
    pass


PROGRAM_A = '''
goal count_down/1
belief limit/1

count_down("N") / (limit("L") & (lambda: N > L)) >> [ show_line("N"), "M = N - 1", count_down("M") ]
count_down("_") >> [ show_line("lift-off"), halt() ]

believe limit(0)
achieve count_down(3)
'''


def _build_a():
    count_down("N") / (limit("L") & (lambda: N > L)) >> [show_line("N"), "M = N - 1", count_down("M")]  # noqa: F821
    count_down("_") >> [show_line("lift-off"), halt()]


def test_program_a_equal_ir_and_trace(capsys):
    program = _pfa(PROGRAM_A)
    dsl = _dsl(_build_a)
    assert program.plans == tuple(dsl.plans)
    t1, d1 = _run(program)
    out1 = capsys.readouterr().out
    t2, d2 = _run(dsl.plans, lambda e: (e.assert_belief(limit(0)), e.achieve(count_down(3))))
    out2 = capsys.readouterr().out
    assert out1 == out2 == "3\n2\n1\nlift-off\n"
    assert t1 == t2 and d1 == d2


# ---------------------------------------------------------------- program B: stages, failure, -goal


class main(Goal):
    pass


class work(Goal):
    pass


class item(Belief):
    pass


PROGRAM_B = '''
goal main/0, work/1
belief item/1

main() >> [ set_stage("s1") ]

stage("s1")
+start() >> [ +item(1), +item(2), work(1) ]
work("N") / item("N") >> [ show_line("working", "N"), -item("N"), fail() ]
-work("N") >> [ show_line("failed", "N"), set_stage("s2") ]

stage("s2")
+start() / item("X") >> [ show_line("left", "X"), halt() ]

achieve main()
'''


def _build_b():
    main() >> [set_stage("s1")]
    stage("s1")
    +start() >> [+item(1), +item(2), work(1)]
    work("N") / item("N") >> [show_line("working", "N"), -item("N"), fail()]
    -work("N") >> [show_line("failed", "N"), set_stage("s2")]
    stage("s2")
    +start() / item("X") >> [show_line("left", "X"), halt()]


def test_program_b_equal_ir_and_trace(capsys):
    program = _pfa(PROGRAM_B)
    dsl = _dsl(_build_b)
    assert program.plans == tuple(dsl.plans)
    t1, d1 = _run(program)
    out1 = capsys.readouterr().out
    t2, d2 = _run(dsl.plans, lambda e: e.achieve(main()))
    out2 = capsys.readouterr().out
    assert out1 == out2 == "working 1\nfailed 1\nleft 2\n"
    assert t1 == t2 and d1 == d2


# ---------------------------------------------------------------- program C: Program 1 with its plan group


class moving_to(Belief):
    pass


class pallet(Belief):
    pass


class bring_to(Belief):
    pass


class pallet_type(Belief):
    pass


class bump(Reactor):
    pass


class lift(Reactor):
    pass


class pick_new_pallet(Goal):
    pass


class drive_to(Goal):
    pass


def drive_and_avoid(move_command, target, next_actions):
    drive_to(target) >> [move_command(target), +moving_to(target)]
    +W.path_completed() / moving_to(target) >> next_actions
    if move_command == W.dijkstra_move_to:
        +W.obstacle() / (moving_to(target) & W.pose("X", "Y", "_")) >> [
            W.stop_robot(),
            W.dijkstra_move_to_excluding(target, "X", "Y"),
        ]
    if move_command == W.move_to:
        +W.obstacle() / moving_to(target) >> [W.stop_robot(), wait_seconds(30), drive_to(target)]


def _build_c():
    pick_new_pallet() >> [set_stage("area-scan")]
    stage("area-scan")
    +start() >> [drive_to("start")]
    drive_and_avoid(W.dijkstra_move_to, "start", [W.activate_scanner(), drive_to("c8")])
    drive_and_avoid(W.move_to, "c8", [W.stop_scanner(), set_stage("to-parking")])
    +pallet("X", "Y") >> [W.stop_robot(), set_stage("pick")]
    stage("pick")
    +start() / pallet("X", "Y") >> [W.rotate_to(90), W.forward_slow("X"), W.activate_bumpers()]
    +bump() >> [W.stop_robot(), W.lift_up()]
    +lift("P") / (lambda: P >= 50) >> [W.lift_stop(), W.identify_pallet_type(), set_stage("to-depot")]  # noqa: F821
    +W.path_completed() >> [W.alarm()]
    stage("to-depot")
    +start() / (pallet_type("T") & bring_to("T", "D")) >> [drive_to("D")]
    +start() >> [W.alarm()]
    drive_and_avoid(W.dijkstra_move_to, "X", [W.lift_down()])
    +lift("P") / (lambda: P <= 5) >> [W.lift_stop(), W.forward_slow(-2), set_stage("area-scan")]  # noqa: F821
    stage("to-parking")
    +start() >> [drive_to("p")]
    drive_and_avoid(W.dijkstra_move_to, "p", [])


def _inputs():
    return [
        (3, lambda e: e.assert_belief(W.path_completed())),  # reached "start": scanner on, go to c8
        (8, lambda e: e.assert_belief(pallet(4, 7))),  # a pallet: stage pick
        (12, lambda e: e.assert_belief(bump())),
        (15, lambda e: e.assert_belief(lift(55))),  # to-depot: no pallet_type -> alarm
        (20, lambda e: e.assert_belief(W.obstacle())),
    ]


def test_program_1_equal_ir_and_trace(capsys):
    text = (PAPER / "program1.pfa").read_text()
    program = _pfa(text, "program1.pfa")
    dsl = _dsl(_build_c)
    assert len(program.plans) == len(dsl.plans) == 23
    for a, b in zip(program.plans, dsl.plans):
        assert a == b, f"{a}\n!=\n{b}"

    def setup(e):
        for t, d in [("pallet-type-a", "dep1"), ("pallet-type-b", "dep2"), ("pallet-type-c", "dep2"), ("pallet-type-d", "dep1")]:
            e.assert_belief(bring_to(t, d))
        e.achieve(pick_new_pallet())

    t1, d1 = _run(program, inputs=_inputs(), cycles=40)
    out1 = capsys.readouterr().out
    t2, d2 = _run(dsl.plans, setup, inputs=_inputs(), cycles=40)
    out2 = capsys.readouterr().out
    assert out1 == out2 and "dijkstra_move_to start" in out1 and "lift_up" in out1
    # The .pfa program also adds the module's PoseSensor (Fig. 3 style) only in fig3; here none.
    assert t1 == t2 and d1 == d2


# ---------------------------------------------------------------- program D: a sensor producing a .pfa-declared belief


class tick(Reactor):
    pass


PROGRAM_D = '''
import pfa_world
reactor tick/1
singleton seen/1

+tick("N") / (lambda: N > 0) >> [ show_line("tick", "N"), +seen("N") ]
+tick(0) >> [ show_line("last tick"), halt() ]

sensor TickSensor(tick, 3)
'''


class seen(SingletonBelief):
    pass


def _build_d():
    +tick("N") / (lambda: N > 0) >> [show_line("tick", "N"), +seen("N")]  # noqa: F821
    +tick(0) >> [show_line("last tick"), halt()]


def test_sensor_produces_declared_belief(capsys):
    program = _pfa(PROGRAM_D)
    dsl = _dsl(_build_d)
    assert program.plans == tuple(dsl.plans)
    t1, _ = _run(program)
    out1 = capsys.readouterr().out
    t2, _ = _run(dsl.plans, lambda e: e.add_sensor(W.TickSensor(tick, 3)))
    out2 = capsys.readouterr().out
    assert out1 == out2 == "tick 2\ntick 1\nlast tick\n"
    assert t1 == t2


def test_group_parameters_seen_by_guards():
    program = _pfa('''
goal g/1
const LIMIT = 5
def over(threshold, label):
    g("N") / (lambda: N > threshold) >> [ show_line(label, "N") ]
over(LIMIT, "big")
over(0, "small")
''')
    guards = [p.context[0] for p in program.plans]
    assert [g.source for g in guards] == ["N > threshold", "N > threshold"]
    assert guards[0].evaluate({"N": 6}) and not guards[0].evaluate({"N": 5})
    assert guards[1].evaluate({"N": 1})
    assert program.plans[0].namespace["LIMIT"] == 5


def test_elif_else_in_groups():
    program = _pfa('''
goal g/0
def pick(kind):
    if kind == "a":
        g() >> [ show_line("is a") ]
    elif kind == "b":
        g() >> [ show_line("is b") ]
    else:
        g() >> [ show_line("other") ]
pick("b")
pick("z")
''')
    assert [str(p) for p in program.plans] == ['g() >> [show_line("is b")]', 'g() >> [show_line("other")]']


def test_guards_see_bindings_inside_comprehensions():
    """A guard means what the DSL's lambda means, comprehensions included."""
    program = _pfa('''
goal g/2
g("N", "L") / (lambda: any(x > N for x in L)) >> [ show_line("N") ]
''')
    guard = program.plans[0].context[0]
    assert guard.evaluate({"N": 1, "L": [0, 2]}) is True
    assert guard.evaluate({"N": 5, "L": [0, 2]}) is False


def test_stage_none_in_pfa_makes_the_plans_after_it_global_as_in_the_dsl(tmp_path, capsys):
    from profeta_lang.cli import main

    path = tmp_path / "stages.pfa"
    path.write_text(
        'goal main/0\nstage("a")\n+start() >> [ show_line("in a"), set_stage("b") ]\nstage(None)\n'
        'main() >> [ show_line("global"), set_stage("a") ]\nstage("b")\n+start() >> [ show_line("in b"), halt() ]\n'
        "achieve main()\n"
    )
    assert main(["run", str(path)]) == 0
    assert capsys.readouterr().out == "global\nin a\nin b\n"
