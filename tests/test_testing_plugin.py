"""The pytest plugin itself (profeta_lang.testing): its options in pytester sessions, and its parts one by one."""

from __future__ import annotations

import sys

import pytest

from profeta_lang import Engine, Goal, RunResult, VirtualClock, defining, show_line
from profeta_lang.core.report import render
from profeta_lang.testing import (
    ScriptError,
    action,
    at,
    belief,
    check_golden,
    normalise_paths,
    parse_script,
    run_program,
    watch,
)
from profeta_lang.testing.golden import GoldenMismatch

GREETER = """\
goal main/0
belief ping/1
reactor unused/0
option virtual_time = True

main() >> [ show_line("WORD") ]
+ping("N") >> [ show_line("ping", "N") ]
-ping("_") >> [ show_line("never") ]
+unused() >> [ show_line("no test sends this") ]

achieve main()
"""

GOLDEN_TEST = """
def test_greets(profeta):
    run = profeta.run("greeter.pfa")
    profeta.golden("golden/greeter.out", run.output)
"""


def _greeter(pytester: pytest.Pytester, word: str = "hello") -> None:
    pytester.path.joinpath("greeter.pfa").write_text(GREETER.replace("WORD", word), encoding="utf-8")


#: inner sessions do without hypothesis's plugin, which would cost a second to load each time
QUIET = ("-p", "no:hypothesispytest")


# ---------------------------------------------------------------- the options, in pytester sessions


def test_profeta_update_writes_the_golden_file_and_then_it_is_compared(pytester):
    _greeter(pytester)
    pytester.makepyfile(test_greeter=GOLDEN_TEST)
    missing = pytester.runpytest(*QUIET)
    missing.assert_outcomes(failed=1)
    missing.stdout.fnmatch_lines(["*no golden file *golden/greeter.out: run `pytest --profeta-update`*"])

    written = pytester.runpytest("--profeta-update", *QUIET)
    written.assert_outcomes(passed=1)
    written.stdout.fnmatch_lines(["*profeta: golden files written*", "created: *golden/greeter.out"])
    assert (pytester.path / "golden" / "greeter.out").read_text(encoding="utf-8") == "hello\n"

    pytester.runpytest(*QUIET).assert_outcomes(passed=1)


def test_a_failing_golden_prints_a_readable_diff(pytester):
    _greeter(pytester)
    pytester.makepyfile(test_greeter=GOLDEN_TEST)
    pytester.runpytest("--profeta-update", *QUIET).assert_outcomes(passed=1)
    _greeter(pytester, "goodbye")
    result = pytester.runpytest(*QUIET)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines([
        "*golden/greeter.out differs from this run:",
        "*golden/greeter.out (expected)",
        "+++ this run",
        "-hello",
        "+goodbye",
        "*`pytest --profeta-update` rewrites the golden file*",
    ])
    assert "plugin.py" not in result.stdout.str()  # the diff, not a traceback into the plugin
    assert "During handling" not in result.stdout.str()  # and only once
    pytester.runpytest("--profeta-update", *QUIET).assert_outcomes(passed=1)
    assert (pytester.path / "golden" / "greeter.out").read_text(encoding="utf-8") == "goodbye\n"


def test_profeta_coverage_lists_every_plan_with_its_count(pytester):
    _greeter(pytester)
    pytester.makepyfile(test_greeter="""
        def test_one(profeta):
            profeta.run("greeter.pfa", script=["at 0: +ping(1)"])

        def test_two(profeta):
            profeta.run("greeter.pfa", script=["at 0: +ping(2)"])
    """)
    result = pytester.runpytest("--profeta-coverage", *QUIET)
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines([
        "*profeta: plan coverage*",
        "runs  where  *stage  plan",
        "   2  greeter.pfa:6 * main()",
        "   2  greeter.pfa:7 * +ping(\"N\")",
        "   0  greeter.pfa:8 * -ping(\"_\")   <- never ran",
        "   0  greeter.pfa:9 * +unused()   <- never ran",
        "2 of 4 plans ran (50%)",
    ])
    assert "plan coverage" not in pytester.runpytest(*QUIET).stdout.str()  # only when asked


# ---------------------------------------------------------------- parts


def test_script_lines_and_their_mistakes():
    inputs = parse_script(["at 2: +a(1); -b(\"x\")", "# a comment", "at 0.5 s: !g()", "at 1: h((1, 2))"])
    assert [(i.time, i.op, i.name, i.args) for i in inputs] == [
        (0.5, "achieve", "g", ()), (1.0, "achieve", "h", ((1, 2),)), (2.0, "add", "a", (1,)), (2.0, "del", "b", ("x",)),
    ]
    with pytest.raises(ScriptError) as bad:
        parse_script(["after 2: +a(1)"])
    assert "expected `at TIME: INPUT`" in str(bad.value) and "^" in str(bad.value)
    with pytest.raises(ScriptError, match="has a variable: input takes constants only"):
        at(1.0, '+a("X")')


def test_inputs_arrive_at_their_time_even_when_the_program_is_idle(tmp_path):
    program = tmp_path / "echo.pfa"
    program.write_text('option virtual_time = True\nreactor heard/1\n+heard("X") >> [ show_line("heard", "X") ]\n', encoding="utf-8")
    run = run_program(program, script=["at 5: +heard(1)", "at 7.25: +heard(2)", "at 50: +heard(3)"], until=10)
    assert [(a.time, str(a)) for a in run.actions()] == [(5.0, 'show_line("heard", 1)'), (7.25, 'show_line("heard", 2)')]
    assert run.outcome is RunResult.TIME_LIMIT and run.time == 10.0
    assert [str(i) for i in run.unapplied] == ["at 50: +heard(3)"]
    idle = run_program(program, script=["at 3: +heard(1)"])
    assert idle.outcome is RunResult.IDLE and idle.output == "heard 1\n" and idle.time == 3.0


def test_golden_files_compare_and_update(tmp_path):
    path = tmp_path / "g" / "x.out"
    assert check_golden(path, "a\nb\n", update=True) == "created"
    assert check_golden(path, "a\nb\n") is None
    assert check_golden(path, "a\nb\n", update=True) is None
    with pytest.raises(GoldenMismatch) as diff:
        check_golden(path, "a\nc\n")
    assert "\n-b\n+c\n" in str(diff.value)
    assert check_golden(path, "a\nc\n", update=True) == "updated"


def test_paths_in_a_trace_are_reduced_to_file_names():
    text = "  plan  +b()  [/home/me/robot/programs/cleaner.pfa:12]\n/x/y/z.py:3:1: error: boom"
    assert normalise_paths(text) == "  plan  +b()  [cleaner.pfa:12]\nz.py:3:1: error: boom"


def test_watch_observes_an_engine_built_in_python():
    class greet(Goal):
        pass

    engine = Engine(VirtualClock())
    with defining(engine):
        greet() >> [show_line("hi")]
    run = watch(engine)
    engine.achieve(greet())
    engine.run(stop_when_idle=True)
    assert run.calls() == ['show_line("hi")']
    assert run.eventually(action("show_line(_)"), within=0) == 0.0
    with pytest.raises(AssertionError, match="expected belief never.* it never happened"):
        run.eventually(belief("never()"))


def test_a_program_that_does_not_compile_fails_the_test_with_its_diagnostics(pytester):
    pytester.path.joinpath("broken.pfa").write_text("goal main/0\nmain() >> [ shw_line(1) ]\n", encoding="utf-8")
    pytester.makepyfile(test_broken="""
        def test_broken(profeta):
            profeta.run("broken.pfa")
    """)
    result = pytester.runpytest(*QUIET)
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*broken.pfa:2:13: error: unknown name `shw_line`*", "*broken.pfa not run: 1 error(s)"])
    assert "Traceback" not in result.stdout.str()


def test_the_plugin_is_installed_as_an_entry_point():
    from importlib.metadata import entry_points

    assert "profeta_lang.testing.plugin" in {ep.value for ep in entry_points(group="pytest11")}



def test_a_run_ends_as_profeta_run_ends_one_stop_hooks_included(tmp_path):
    (tmp_path / "door_io.py").write_text(
        "from profeta_lang import Sensor\n"
        "class Door(Sensor):\n"
        "    events = []\n"
        "    def sense(self):\n        return None\n"
        "    def start(self):\n        Door.events.append(('start', self.engine.clock.now()))\n"
        "    def stop(self):\n        Door.events.append(('stop', self.engine.clock.now()))\n",
        encoding="utf-8",
    )
    program = tmp_path / "door.pfa"
    program.write_text("from door_io import Door\noption virtual_time = True\nsensor Door()\n", encoding="utf-8")
    run = run_program(program, until=3)
    assert run.outcome is RunResult.TIME_LIMIT
    assert sys.modules["door_io"].Door.events == [("start", 0.0), ("stop", 3.0)]


def test_a_program_built_in_python_runs_like_a_pfa_one():
    from profeta_lang import PlanCollector, Reactor

    class bell(Reactor):
        pass

    collector = PlanCollector()
    with defining(collector):
        +bell("N") >> [show_line("ring", "N")]
    run = run_program(collector.program(), virtual=True, script=["at 2: +bell(1)", "at 4.5: +bell(2)"])
    assert [(a.time, str(a)) for a in run.actions()] == [(2.0, 'show_line("ring", 1)'), (4.5, 'show_line("ring", 2)')]
    assert run.output == "ring 1\nring 2\n" and run.outcome is RunResult.IDLE


ROBOT = """\
from robot_acts import go_to
option virtual_time = True
goal patrol/1

patrol("C") >> [ go_to("C") ]
-patrol("C") >> [ show_line("gave up", "C") ]

achieve patrol("c8")
"""


def test_errors_are_a_list_of_diagnostics_that_still_reads_as_the_old_text(tmp_path, monkeypatch):
    (tmp_path / "robot_acts.py").write_text(
        "from profeta_lang import Action\n\nclass go_to(Action):\n    def execute(self):\n        pass\n",
        encoding="utf-8")
    (tmp_path / "robot.pfa").write_text(ROBOT, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    from profeta_lang.testing import fail_action

    run = run_program("robot.pfa", faults=[fail_action("go_to", error="blocked")])
    assert len(run.errors) == 1 and [e.severity for e in run.errors] == ["error"]
    error = run.errors[0]
    # the action's arguments stay in the message, as the plan called it
    assert error.message.startswith('go_to("c8") failed: blocked')
    assert error.at == "robot.pfa:5" and error.plan == 'patrol("C")'
    # the old uses: a substring test, and str() is every diagnostic rendered as `profeta run` prints them
    assert 'go_to("c8") failed: blocked' in run.errors
    assert str(run.errors) == "".join(render(d) + "\n" for d in run.diagnostics)
    assert str(error) == render(run.diagnostics[0])
    assert "no such text" not in run.errors
    clean = run_program("robot.pfa")
    assert clean.errors == [] and str(clean.errors) == "" and clean.errors == ""
    assert run.errors != "" and run.errors == str(run.errors)
