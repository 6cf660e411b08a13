"""Golden runs of the forklift (Program 1) on every scenario, in both front ends.

The first users of the pytest plugin (``profeta_lang.testing``, docs/testing.md).
Each scenario in ``programs/scenarios/`` is a case. Its expected log is
``tests/golden/forklift/<scenario>.out`` and its expected end state (taken
from the simulator, not from the log) ``<scenario>.state.json``. The DSL
program (``programs/forklift_dsl.py``) and the .pfa program
(``programs/forklift.pfa``, run by ``profeta.run`` with its own options)
must both match them byte for byte.

Regenerate after an intended change (then review ``git diff tests/golden``)::

    pytest tests/test_forklift_golden.py --profeta-update
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs"
GOLDEN = ROOT / "tests" / "golden" / "forklift"
if str(PROGRAMS) not in sys.path:
    sys.path.insert(0, str(PROGRAMS))

import forklift_dsl  # noqa: E402
from warehouse import World, current_world, load_scenario, set_world  # noqa: E402
from warehouse.layout import NODES, PARKING  # noqa: E402
from warehouse.scenario import SCENARIO_DIR  # noqa: E402

from profeta_lang.testing import action, failure, stage  # noqa: E402

CASES = sorted(p.stem for p in SCENARIO_DIR.glob("*.json"))


def run_dsl(name: str) -> tuple[str, World, int]:
    world = World(load_scenario(name), out=io.StringIO())
    status = forklift_dsl.main(["--scenario", name], world=world)
    return world.out.getvalue(), world, status


_RUNS: dict = {}  # scenario -> (its .pfa run, its world), kept for the tests that read the same run's trace


def run_pfa(profeta, name: str):
    """The .pfa program on a fresh world of scenario ``name``: the run (its log is what it printed) and the world."""
    if name not in _RUNS:
        set_world(World(load_scenario(name)))  # out=None: the world logs on stdout, which the run keeps
        run = profeta.run(PROGRAMS / "forklift.pfa", wall_timeout=120)
        assert current_world().outcome is not None, "the run did not finish"
        _RUNS[name] = (run, current_world())
    return _RUNS[name]


def end_state(world: World, status: int) -> dict:
    """Where everything is at the end, read from the simulator."""
    pallets = {}
    for p in world.pallets:
        if p.on_forks:
            pallets[p.name] = "forks"
        elif p.station is not None:
            pallets[p.name] = p.station
        else:
            pallets[p.name] = world.depot_at(p.position) or f"({p.position.x:.2f}, {p.position.y:.2f})"
    pose = world.motion.pose
    return {
        "exit_status": status,
        "problems": world.outcome.problems if world.outcome else ["not finished"],
        "pallets": pallets,
        "robot": {"x": round(pose.x, 3), "y": round(pose.y, 3), "heading": round(pose.heading, 1), "idle": world.motion.idle},
        "obstacles_met": world.obstacles_met,
        "simulated_ms": world.t_ms,
    }


def check_against_scenario(name: str, world: World, status: int) -> None:
    """The end state the scenario implies, independent of any golden file."""
    sc = world.scenario
    assert status == (0 if world.outcome.ok else 1)
    if all(sc.depot_for(t) for _, t in sc.pallets):
        assert status == 0, world.outcome.problems
        for p in world.pallets:
            assert not p.on_forks and p.station is None
            assert world.depot_at(p.position) == sc.depot_for(p.type), p
        assert world.motion.idle
        assert (round(world.motion.pose.x, 6), round(world.motion.pose.y, 6)) == NODES[PARKING]
    else:
        assert status == 1
        assert world.outcome.problems[0].startswith("alarm raised")


@pytest.mark.parametrize("name", CASES)
def test_forklift_golden(profeta, name):
    log, world, status = run_dsl(name)
    state = end_state(world, status)
    check_against_scenario(name, world, status)
    profeta.golden(f"golden/forklift/{name}.out", log)
    profeta.golden(f"golden/forklift/{name}.state.json", json.dumps(state, indent=2) + "\n")

    run, pfa_world = run_pfa(profeta, name)
    assert run.halted and run.exit_status == status
    assert run.output == log, "the .pfa and DSL programs must give the same trace"
    assert end_state(pfa_world, run.exit_status) == state


def test_the_pfa_forklift_decides_as_the_paper_says(profeta):
    """Not only the log: the plans, stages and actions of the default scenario, from the trace."""
    run, _ = run_pfa(profeta, "default")
    assert [s.new for s in run.stages][:4] == ["area-scan", "pick", "to-depot", "area-scan"]
    assert run.stages[-1].new == "to-parking"
    picked = run.eventually(action("lift_up()"))
    run.eventually(stage("to-depot"), within=20, after=picked)
    run.never(failure())
    assert run.calls("report_and_halt") == ["report_and_halt()"]
    assert run.chose("forklift.pfa:26")  # pick_new_pallet()
    assert run.kb.value('pose(_, "Y", _)') == 3.0


def test_obstacle_cases_really_avoid():
    log, world, _ = run_dsl("obstacle_dijkstra")
    assert world.obstacles_met == 1
    line = next(l for l in log.splitlines() if "dijkstra_move_to_excluding" in l)
    assert "avoiding n2" in line and "> n2 >" not in line
    log, world, _ = run_dsl("obstacle_straight")
    assert world.obstacles_met == 2
    assert log.count("program blocked for 30.000 s") == 2


def test_the_forklift_with_wait_instead_of_wait_seconds_decides_the_same_without_going_blind(profeta, tmp_path):
    """Program 1 blocks for 30 s when a person stands ahead (wait_seconds): its trace is the paper's, so it stays.

    With ``wait(30)`` (R24) only that intention waits: the robot does the
    same, and its sensors are polled meanwhile, so no "program blocked" line.
    """
    blocking = "wait_seconds(30), drive_to(target) ]"
    text = (PROGRAMS / "forklift.pfa").read_text(encoding="utf-8")
    assert text.count(blocking) == 1
    line = next(l for l in text.splitlines() if blocking in l)
    waiting = tmp_path / "forklift_waits.pfa"
    waiting.write_text(text.replace(line, line.split(blocking)[0] + "wait(30), drive_to(target) ]"), encoding="utf-8")
    set_world(World(load_scenario("obstacle_straight")))
    run = profeta.run(waiting, wall_timeout=120)
    assert current_world().outcome is not None and current_world().obstacles_met == 2
    golden = (GOLDEN / "obstacle_straight.out").read_text(encoding="utf-8").splitlines(keepends=True)
    assert run.output == "".join(l for l in golden if "program blocked for 30.000 s" not in l)


def test_profeta_run_cli_output_is_byte_identical_across_processes():
    outs = []
    for seed in ("1", "2"):
        env = dict(os.environ, PROFETA_SCENARIO="obstacle_dijkstra", PYTHONHASHSEED=seed)
        proc = subprocess.run(
            [sys.executable, "-m", "profeta_lang.cli", "run", "-q", str(PROGRAMS / "forklift.pfa")],
            cwd=ROOT, env=env, capture_output=True, timeout=120,
        )
        assert proc.returncode == 0, proc.stderr.decode()
        outs.append(proc.stdout)
    assert outs[0] == outs[1] == (GOLDEN / "obstacle_dijkstra.out").read_bytes()
