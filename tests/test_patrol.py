"""programs/patrol.pfa: a mission written with goals that wait (R24, R25), tested with the pytest plugin.

The default run's log and trace are golden files under ``tests/golden/patrol/``
(``pytest --profeta-update`` rewrites them). The other tests change the run
without editing the program.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from profeta_lang import RunResult
from profeta_lang.testing import action, belief, failure, plan

ROOT = Path(__file__).resolve().parent.parent
PATROL = ROOT / "programs" / "patrol.pfa"


def test_the_default_run_matches_its_golden_log_and_trace(profeta):
    run = profeta.run(PATROL, trace=True)
    assert run.outcome is RunResult.HALTED and run.exit_status == 0
    profeta.golden("golden/patrol/default.out", run.output)
    profeta.golden("golden/patrol/default.trace", run.trace_text())


def test_profeta_run_prints_the_same_log_as_the_plugin(profeta):
    proc = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", str(PATROL)],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # the timeout at b2 is handled by -visit: said only with -v
    profeta.golden("golden/patrol/default.out", proc.stdout)


def test_the_unreachable_waypoint_is_given_up_after_30_s_and_the_patrol_goes_on(profeta):
    run = profeta.run(PATROL)
    assert run.first(failure('visit("b2")')) == 36.0  # at b2 from t=6: 30 s of the engine's clock
    assert any(f.message.startswith('timed out after 30 s waiting for +arrived("b2")') for f in run.log.failures)
    assert run.first(belief('unreachable("b2")')) == 36.0
    assert run.first(action('take_photo("c8")')) == 41.0  # the patrol went on: 5 m to c8


def test_the_sensors_are_read_while_a_goal_waits(profeta):
    run = profeta.run(PATROL)
    # The person crosses at t=2, while visit("a1") waits for +arrived("a1"): the obstacle plan runs then.
    assert run.first(plan("+obstacle()")) == 2.0
    assert run.first(action('take_photo("a1")')) == 6.0  # 4 m at 1 m/s, and 2 s standing still


def test_with_a_full_battery_the_patrol_never_recharges(profeta):
    run = profeta.run(PATROL, sensors={"Battery": [(0, "battery(90)")]})
    run.never(action("charge()"))
    assert run.outcome is RunResult.HALTED
