"""Golden runs of the forklift (Program 1) on every scenario, in both front ends.

Each scenario in ``programs/scenarios/`` is a case. Its expected log is
``tests/golden/forklift/<scenario>.out`` and its expected end state (taken
from the simulator, not from the log) ``<scenario>.state.json``. The DSL
program (``programs/forklift_dsl.py``) and the .pfa program
(``programs/forklift.pfa``) must both match them byte for byte.

Regenerate after an intended change (then review the diff)::

    PROFETA_REGEN_GOLDEN=1 /work/venv/bin/pytest tests/test_forklift_golden.py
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
from warehouse import World, load_scenario, set_world  # noqa: E402
from warehouse.layout import NODES, PARKING  # noqa: E402
from warehouse.scenario import SCENARIO_DIR  # noqa: E402

from profeta_lang import Engine, VirtualClock  # noqa: E402
from profeta_lang.errors import Severity  # noqa: E402
from profeta_lang.pfa.compiler import compile_file  # noqa: E402

REGEN = os.environ.get("PROFETA_REGEN_GOLDEN") == "1"
CASES = sorted(p.stem for p in SCENARIO_DIR.glob("*.json"))


def run_dsl(name: str) -> tuple[str, World, int]:
    world = World(load_scenario(name), out=io.StringIO())
    status = forklift_dsl.main(["--scenario", name], world=world)
    return world.out.getvalue(), world, status


def run_pfa(name: str) -> tuple[str, World, int]:
    compiled = compile_file(str(PROGRAMS / "forklift.pfa"))
    errors = [d for d in compiled.diagnostics if d.severity is Severity.ERROR]
    assert not errors, errors
    reports: list = []
    engine = Engine(VirtualClock(), reporter=reports.append)
    world = set_world(World(load_scenario(name), out=io.StringIO()))
    engine.load(compiled.program)
    engine.run(wall_timeout=120)
    assert world.outcome is not None, "the run did not finish"
    return world.out.getvalue(), world, world.outcome.exit_status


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
def test_forklift_golden(name):
    log, world, status = run_dsl(name)
    state = end_state(world, status)
    out_file, state_file = GOLDEN / f"{name}.out", GOLDEN / f"{name}.state.json"
    if REGEN:
        out_file.write_text(log, encoding="utf-8")
        state_file.write_text(json.dumps(state, indent=2) + "\n", encoding="utf-8")
    assert out_file.exists(), f"no golden log for {name}: run with PROFETA_REGEN_GOLDEN=1"
    check_against_scenario(name, world, status)
    assert log == out_file.read_text(encoding="utf-8")
    assert state == json.loads(state_file.read_text(encoding="utf-8"))

    pfa_log, pfa_world, pfa_status = run_pfa(name)
    assert pfa_log == log, "the .pfa and DSL programs must give the same trace"
    assert end_state(pfa_world, pfa_status) == state


def test_obstacle_cases_really_avoid():
    log, world, _ = run_dsl("obstacle_dijkstra")
    assert world.obstacles_met == 1
    line = next(l for l in log.splitlines() if "dijkstra_move_to_excluding" in l)
    assert "avoiding n2" in line and "> n2 >" not in line
    log, world, _ = run_dsl("obstacle_straight")
    assert world.obstacles_met == 2
    assert log.count("program blocked for 30.000 s") == 2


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
