"""Testing robot programs with pytest: deterministic runs on virtual time, and what to assert on them.

``pip install profeta_lang`` installs a pytest plugin (``profeta_lang.testing.plugin``)
with the ``profeta`` fixture and two options, ``--profeta-update`` (rewrite
golden files) and ``--profeta-coverage`` (which plans ran). Everything is
also usable without the fixture::

    from profeta_lang.testing import run_program, at, fail_action, action, stage

    run = run_program("programs/cleaner.pfa",
                      script=[at(3.0, "+obstacle()")],
                      sensors={"BatteryMonitor": [(0, "battery(90)"), (20, "battery(10)")]},
                      faults=[fail_action("vacuum", at=30)])
    assert run.halted
    run.eventually(stage("charge"), within=25)
    run.never(action('vacuum("office")'))

Jason's agents run with :func:`run_asl` (``profeta.run("agent.asl")``)::

    run = run_asl("counter.asl")
    assert run.printed() == ["counting", "tick 1", "tick 2", "tick 3", "done"]
    assert "count(3)" in run.beliefs() and "tick" in run.achieved()

``docs/testing.md`` is the tutorial. May import: :mod:`profeta_lang.launch`,
:mod:`profeta_lang.views` and what is below them (the ``.pfa`` compiler only on
first use: pytest loads the plugin in every session).
"""

from .asl import AslBeliefs, AslRun, python_value, run_asl
from .asl_watch import AslPlanChoice, GoalOutcome, Printed
from .conditions import Condition, action, belief, failure, halted, plan, stage, state
from .coverage import PlanCoverage
from .faults import Fault, InjectedFault, fail_action, raise_in_sensor
from .golden import GoldenMismatch, check_golden, normalise_paths
from .record import ActionCall, Beliefs, Failure, PlanChoice, StageChange, TraceLog
from .reported import Errors, Reported
from .run import DEFAULT_WALL_TIMEOUT, LoadError, Run, run_program, watch
from .script import Input, ScriptedSensor, ScriptError, at, parse_script, scripted

__all__ = [
    "run_program", "watch", "Run", "LoadError", "DEFAULT_WALL_TIMEOUT",
    "at", "parse_script", "Input", "ScriptedSensor", "scripted", "ScriptError",
    "fail_action", "raise_in_sensor", "Fault", "InjectedFault",
    "Condition", "action", "plan", "failure", "halted", "belief", "stage", "state",
    "ActionCall", "PlanChoice", "StageChange", "Failure", "Beliefs", "TraceLog", "Errors", "Reported",
    "check_golden", "normalise_paths", "GoldenMismatch", "PlanCoverage",
    "run_asl", "AslRun", "AslBeliefs", "python_value", "Printed", "GoalOutcome", "AslPlanChoice",
]
