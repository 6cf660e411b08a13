"""The simulator showcases, programs/sim/ (docs/simulators.md): ir-sim's patrol and rware's fleet.

They need the ``sim`` extra (``pip install ".[sim]"``): without it these tests
skip, except in CI (CI=true), where a missing extra is a failure. The logs
are golden files under ``tests/golden/sim/`` (``pytest --profeta-update``
rewrites them).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang import RunResult
from profeta_lang.testing import action, belief

if not all(importlib.util.find_spec(m) for m in ("irsim", "rware", "gymnasium", "PIL")):
    if os.environ.get("CI", "").lower() == "true":
        raise RuntimeError('CI: the simulator showcases need the sim extra (pip install ".[sim]")')
    pytest.skip('the sim extra is not installed (pip install ".[sim]")', allow_module_level=True)

ROOT = Path(__file__).resolve().parent.parent
SIM = ROOT / "programs" / "sim"
PATROL = SIM / "patrol.pfa"
FLEET = [f"r0={SIM / 'rware_fleet.pfa'}", f"r1={SIM / 'rware_fleet.pfa'}", str(SIM / "rware_dispatcher.pfa")]


def _profeta(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=120)


def test_the_patrol_matches_its_golden_log_and_gives_the_same_trace_twice(profeta):
    first = profeta.run(PATROL, trace=True)
    assert first.outcome is RunResult.HALTED and first.exit_status == 0
    profeta.golden("golden/sim/patrol.out", first.output)
    assert profeta.run(PATROL, trace=True).trace_text() == first.trace_text()


def test_the_patrol_steers_round_the_post_gives_up_the_closed_room_and_recharges(profeta):
    run = profeta.run(PATROL)
    assert run.first(belief("near_obstacle(_)")) is not None  # the lidar saw the post on the way to a1
    assert run.first(action("charge()")) is not None
    assert run.first(belief('unreachable("b2")')) == pytest.approx(53.9)  # 30 s of the engine's clock after it set off
    assert run.first(belief('visited("c8")')) is not None


def test_profeta_run_prints_the_patrols_golden_log_and_nothing_else(profeta):
    proc = _profeta("-q", str(PATROL))
    assert (proc.returncode, proc.stderr) == (0, "")  # ir-sim's banner and log lines never show
    profeta.golden("golden/sim/patrol.out", proc.stdout)


def test_the_patrol_replays_from_its_recording(tmp_path):
    rec = tmp_path / "patrol.jsonl"
    first = _profeta("-q", str(PATROL), "--record", str(rec))
    again = _profeta("-q", str(PATROL), "--replay", str(rec))  # the world steps, its readings are the recording's
    alone = _profeta("-q", str(PATROL), "--replay", str(rec), "--no-sensors")
    assert (first.returncode, again.returncode, alone.returncode) == (0, 0, 0), again.stderr + alone.stderr
    assert again.stdout == first.stdout
    # Without its sensors the world never steps (the summary's steps and metres are 0): the
    # plans alone take the recorded readings, to the same decisions at the same times.
    assert alone.stdout.splitlines()[:-1] == first.stdout.splitlines()[:-1]


def test_the_rware_fleet_matches_its_golden_log_and_the_environments_reward(profeta, tmp_path):
    proc = _profeta("-q", *FLEET, "--trace-json", str(tmp_path / "a-{name}.jsonl"))
    assert (proc.returncode, proc.stderr) == (0, "")
    profeta.golden("golden/sim/rware_fleet.out", proc.stdout)
    assert proc.stdout.rstrip().endswith("(they agree)")  # the deliveries told are the environment's reward
    again = _profeta("-q", *FLEET, "--trace-json", str(tmp_path / "b-{name}.jsonl"))
    for name in ("r0", "r1", "dispatcher"):
        assert (tmp_path / f"a-{name}.jsonl").read_bytes() == (tmp_path / f"b-{name}.jsonl").read_bytes()


def test_the_rware_fleet_renders_a_gif(tmp_path):
    from PIL import Image

    gif = tmp_path / "fleet.gif"
    proc = _profeta("-q", "--render", str(gif), *FLEET)
    assert proc.returncode == 0, proc.stderr
    with Image.open(gif) as image:
        assert image.n_frames > 50 and image.size == (160, 176)


def test_the_docs_cartpole_binding_runs_as_written(tmp_path):
    import re

    text = (ROOT / "docs" / "simulators.md").read_text(encoding="utf-8")
    binding = re.findall(r"```python\n(.*?)```", text, re.S)[0]
    program = re.findall(r"```\n(# cartpole.pfa.*?)```", text, re.S)[0]
    assert len(binding.splitlines()) < 30  # "a new environment in under 30 lines"
    (tmp_path / "cartpole_world.py").write_text(binding, encoding="utf-8")
    (tmp_path / "cartpole.pfa").write_text(program, encoding="utf-8")
    proc = _profeta(str(tmp_path / "cartpole.pfa"))
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "over: terminated\n", "")


def test_the_w15_bench_replays_the_controllers_answers_and_steps_the_same_actions():
    # W15 (bench/README.md) takes the programs' own policies out by replaying their answers: that must
    # give the world the very actions computing them gives, and the direct side must take them all.
    from bench.workloads.w15_sim import Workload

    work = Workload("rware")
    assert len(work.actions) == 300 and len(work.answers) > 0
    computed = work.through_adapter([], keep=True)
    assert computed == work.actions
    assert work.through_adapter() == work.actions  # replayed: checked inside too
    work.directly()
