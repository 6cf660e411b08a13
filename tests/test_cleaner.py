"""programs/cleaner.pfa, tested with the pytest plugin (profeta_lang.testing): one test per feature.

The default run's log and trace are golden files under ``tests/golden/cleaner/``
(``pytest --profeta-update`` rewrites them). The other tests change the run
without editing the program: scripted input, a scripted battery, faults.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang import RunResult
from profeta_lang.testing import (
    action,
    at,
    belief,
    fail_action,
    failure,
    halted,
    plan,
    raise_in_sensor,
    stage,
    state,
)

ROOT = Path(__file__).resolve().parent.parent
CLEANER = ROOT / "programs" / "cleaner.pfa"


@pytest.fixture
def default_run(profeta):
    return profeta.run(CLEANER, trace=True)


#: inner sessions do without hypothesis's plugin, which would cost a second to load each time
QUIET = ("-p", "no:hypothesispytest")


# ---------------------------------------------------------------- golden runs


def test_the_default_run_matches_its_golden_log_and_trace(profeta, default_run):
    assert default_run.outcome is RunResult.HALTED and default_run.exit_status == 0
    profeta.golden("golden/cleaner/default.out", default_run.output)
    profeta.golden("golden/cleaner/default.trace", default_run.trace_text())


def test_profeta_run_prints_the_same_log_as_the_plugin(profeta):
    """The program's options (virtual clock, poll period) are applied alike: same log, byte for byte."""
    proc = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", str(CLEANER)],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr  # the office's failure is handled (-clean): said only with -v
    profeta.golden("golden/cleaner/default.out", proc.stdout)


# ---------------------------------------------------------------- what happened


def test_actions_are_recorded_with_their_arguments_times_and_places(default_run):
    first = default_run.actions()[:3]
    assert [(str(a), a.time, a.at) for a in first] == [
        ('drive_to("hall")', 0.0, "programs/cleaner.pfa:27"),
        ('vacuum("hall")', 4.0, "programs/cleaner.pfa:30"),
        ('drive_to("kitchen")', 9.0, "programs/cleaner.pfa:27"),
    ]
    assert default_run.calls("vacuum") == ['vacuum("hall")', 'vacuum("kitchen")', 'vacuum("bedroom")']
    assert [a.args for a in default_run.actions("charge")] == [()]


def test_plans_chosen_by_file_line_and_by_head(default_run):
    assert default_run.chose("cleaner.pfa:28")  # -clean("R"): the failure plan ran
    assert [p.bindings for p in default_run.plans("cleaner.pfa:28")] == [{"R": "office"}]
    assert [p.time for p in default_run.plans("+battery_low()")] == [27.5]
    assert not default_run.chose('-scrub("R")')  # no vacuuming failed on its own


def test_stages_entered_and_goals_failed(default_run):
    assert [s.new for s in default_run.stages] == ["cleaning", "charge", "cleaning", "home"]
    assert default_run.entered("charge") == [27.5]
    assert default_run.failed_goals() == ['clean("office")']
    assert "the office door is closed" in default_run.failures[0].message


def test_the_kb_at_a_time_and_at_the_end(default_run):
    at_10 = default_run.kb_at(10.0)
    assert 'dirty("kitchen")' in at_10 and 'dirty("hall")' not in at_10
    assert at_10.value('battery("L")') == 45
    assert default_run.kb_at(50.0).value('heading_to("R")') == "dock"
    assert 'skipped("office")' in default_run.kb and 'dirty(_)' not in default_run.kb


def test_eventually_within_and_never(default_run):
    low = default_run.eventually(belief('battery("L")', where=lambda L: L < 25), within=30)
    assert default_run.eventually(stage("charge"), within=1, after=low) == low
    assert default_run.eventually(action("charge()"), within=20, after=low) == 43.0
    default_run.never(action('vacuum("office")'))
    default_run.never(failure(), within=70)  # the office is tried only after the bedroom
    default_run.never(state(lambda kb, s: s == "home" and 'dirty("kitchen")' in kb, "home with a dirty kitchen"))
    default_run.eventually(halted(), within=100)
    with pytest.raises(AssertionError, match=r"expected stage home within 10 s after t=0: it happened first at t=73.5"):
        default_run.eventually(stage("home"), within=10)
    with pytest.raises(AssertionError, match=r'expected never plan cleaner.pfa:28 .*at t=73.5, -clean\("R"\)'):
        default_run.never(plan("cleaner.pfa:28"))


# ---------------------------------------------------------------- changing the run


def test_scripted_input_at_virtual_times(profeta):
    run = profeta.run(CLEANER, script=["at 2.5: +obstacle()", "at 60: -dirty(\"bedroom\")"])
    stops = [a.time for a in run.actions("stop")]
    assert stops[0] == 2.5  # the reactor, at the scripted time
    assert run.actions("resume")[0].time == 4.5
    run.never(action('drive_to("bedroom")'), after=60)  # it forgot the bedroom before going back there
    assert run.kb_at(59.0).query('dirty("R")') == [{"R": "bedroom"}, {"R": "office"}]


def test_scripted_goal_and_a_python_call(profeta):
    seen = []
    run = profeta.run(CLEANER, script=[at(1.0, "!skip(\"hall\")", lambda engine: seen.append(engine.clock.now()))])
    assert seen == [1.0]
    assert run.output.splitlines()[1:3] == ["skipping hall", "[   1.000] drive_to kitchen: 9.0 m (battery 59%)"]
    assert 'skipped("hall")' in run.kb


def test_a_scripted_battery_sends_the_robot_to_charge(profeta):
    readings = [(0, "battery(90)"), (6, ["battery(20)", "+battery_low()"]), (30, "+battery_full()")]
    run = profeta.run(CLEANER, sensors={"BatteryMonitor": readings})
    assert run.entered("charge") == [6.0]
    assert run.entered("cleaning") == [0.0, 30.0]
    assert run.eventually(action('drive_to("dock")'), within=0.5, after=6.0) == 6.0
    assert run.kb_at(7.0).value('battery("L")') == 20


def test_a_failing_vacuum_is_handled_by_the_failure_plan(profeta):
    run = profeta.run(CLEANER, faults=[fail_action("vacuum", at=15)])
    assert run.faults[0].fired == [17.0]
    assert run.failed_goals() == ['scrub("kitchen")', 'clean("office")']
    assert run.chose('-scrub("R")') and "skipping kitchen" in run.output
    assert run.exit_status == 1  # the kitchen is still dirty
    assert 'vacuum("kitchen") failed: fault injected by the test at t=17.000' in run.errors


def test_a_raising_sensor_is_reported_and_the_robot_goes_on(profeta):
    run = profeta.run(CLEANER, faults=[raise_in_sensor("BatteryMonitor", at=10, times=3, error="flat cable")])
    assert run.faults[0].fired == [10.0, 10.5, 11.0]
    # R22: the first failure is reported, the repeats counted; sensor_failing(...) holds meanwhile
    assert [f.time for f in run.failures if "BatteryMonitor" in f.message] == [10.0]
    assert "sensor BatteryMonitor raised InjectedFault: flat cable" in run.errors
    assert run.failures[0].at.startswith("programs/cleaner_world.py:")  # the sensor's own code, not the plugin's
    assert 'sensor_failing("BatteryMonitor")' in run.kb_at(10.6)
    assert [w.message for w in run.warnings] == ["sensor BatteryMonitor works again after 3 failures"]
    assert 'sensor_failing(_)' not in run.kb
    assert run.halted and run.exit_status == 0


def test_mistakes_in_a_script_fail_the_test_with_a_caret(pytester):
    pytester.makepyfile(f"""
        def test_bad_line(profeta):
            profeta.run({str(CLEANER)!r}, script=["at 2: +obstacle("])

        def test_unknown_sensor(profeta):
            profeta.run({str(CLEANER)!r}, sensors={{"Battery": []}})
    """)
    result = pytester.runpytest(*QUIET)
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines(["*<input: obstacle(>:1:*", "*obstacle(*", "*^*",
                                 "*the program has no sensor Battery (its sensors: DirtMap, MotionSensor*"])
    assert "testing/run.py" not in result.stdout.str()  # no traceback into the plugin
    assert "During handling" not in result.stdout.str()


def test_stepping_moves_the_robot_as_a_run_does(profeta):
    from profeta_lang.launch import build_engine
    from profeta_lang.pfa import load_program

    engine = build_engine(load_program(str(CLEANER)))
    for _ in range(20):
        engine.step()
    world = sys.modules["cleaner_world"].world_of(engine)
    ran = profeta.run(CLEANER, max_cycles=20)
    assert ran.outcome is RunResult.CYCLE_LIMIT
    assert engine.clock.now() == ran.time == 6.5
    assert world.x == 4.0 and world.vacuuming == "hall"  # it drove to the hall and started vacuuming


def test_coverage_shows_the_failure_plan_only_a_fault_reaches(pytester):
    pytester.makepyfile(f"""
        from profeta_lang.testing import fail_action

        def test_default(profeta):
            profeta.run({str(CLEANER)!r})

        def test_fault(profeta):
            profeta.run({str(CLEANER)!r}, faults=[fail_action("vacuum", at=15)])
    """)
    result = pytester.runpytest("--profeta-coverage", "-k", "default", *QUIET)
    result.stdout.fnmatch_lines(["*0  *cleaner.pfa:31  cleaning  -scrub(\"R\")   <- never ran", "17 of 18 plans ran (94%)"])
    result = pytester.runpytest("--profeta-coverage", *QUIET)
    result.stdout.fnmatch_lines(["*1  *cleaner.pfa:31  cleaning  -scrub(\"R\")", "18 of 18 plans ran (100%)"])
