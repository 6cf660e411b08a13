"""profeta_lang.sim (R39, docs/simulators.md) on worlds that need no simulator installed.

``tests/data/sim/line_world.py`` is a cart in Gymnasium's shape and a
two-agent world in PettingZoo's parallel shape, written here without either
library; both print from Python and to the file descriptors at every step.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang import Engine, RunResult
from profeta_lang.core.clock import VirtualClock
from profeta_lang.sim import Sim

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data" / "sim"
LINE = DATA / "line.pfa"
LINE_OUT = "mark 1\nmark 2\nmark 3\nmark 4\nmark 5\nover terminated\nsteps 10 world 2.5 clock 2.5 reward 10.0\n"


def _profeta(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=60, env={**os.environ, **(env or {})})


def _line_world():
    return sys.modules["line_world"]  # imported by the program's `from line_world import *`


class _Count:
    """An environment that counts its steps; dt 0.1."""

    dt = 0.1

    def reset(self, seed=None, options=None):
        self.n = 0
        return 0, {}

    def step(self, action):
        self.n += 1
        return self.n, 0.0, False, False, {}


@pytest.mark.parametrize("poll", [0.1, 0.03, 0.25])
def test_r39_the_world_steps_on_the_clocks_grid_and_a_thousand_steps_are_exactly_100_s(poll):
    sim = Sim(_Count, max_steps=1000)
    eng = Engine(clock=VirtualClock(), poll_period=poll)
    eng.add_sensor(sim.sensor("Count", lambda r: [])())
    assert eng.run(until=100.05) is RunResult.TIME_LIMIT  # a poll at or after t=100 takes the 1000th step
    world = sim.world_for(eng)
    # Added up in floats, 0.1 a thousand times is 99.9999999999986: the world counts whole ticks.
    assert (world.steps, world.time, eng.clock.now()) == (1000, 100.0, 100.05)
    assert world.env.n == 1000 and world.over == "truncated"


def test_r39_the_commands_of_a_cycle_are_applied_in_one_step(profeta):
    run = profeta.run(LINE)
    assert run.outcome is RunResult.HALTED and run.output == LINE_OUT
    log = _line_world().LOG[-10:]
    # move(-1) then move(1) in the first cycle: one step, with the last; held after (hold=True)
    assert log == [(i, 1) for i in range(1, 11)]


def test_r39_the_same_seed_gives_the_same_trace_and_another_seed_another(profeta, monkeypatch):
    first, second = (profeta.run(LINE, trace=True).trace_text() for _ in range(2))
    assert first == second and "seen(0.013)" in first
    monkeypatch.setattr(_line_world().sim, "seed", 2)
    assert profeta.run(LINE, trace=True).trace_text() != first


def test_r39_the_simulators_prints_never_reach_the_programs_output():
    # line_world's env prints at import, at reset and at every step, from Python and to fds 1 and 2
    proc = _profeta("run", str(LINE))
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, LINE_OUT, "")


def test_r39_the_agents_of_one_clock_share_one_world_and_their_commands_make_one_step():
    proc = _profeta("run", f"a={DATA / 'pair.pfa'}", f"b={DATA / 'pair.pfa'}")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    both = "actions [{'a': 1, 'b': 1}, {'a': 0, 'b': 0}, {'a': 0, 'b': 0}, {'a': 0, 'b': 0}]"
    # (In a system what an agent's Python code prints carries its name, as show_line's lines do.)
    assert lines == [f"[a] a: steps 4 time 2.0 rewards [('a', 1.0), ('b', 1.0)]", f"[a] a: {both}",
                     f"[b] b: steps 4 time 2.0 rewards [('a', 1.0), ('b', 1.0)]", f"[b] b: {both}"]


def test_r39_a_simulated_run_replays_from_its_recording(tmp_path):
    rec, t1, t2 = tmp_path / "rec.jsonl", tmp_path / "t1.jsonl", tmp_path / "t2.jsonl"
    first = _profeta("run", str(LINE), "--record", str(rec), "--trace-json", str(t1))
    again = _profeta("run", str(LINE), "--replay", str(rec), "--trace-json", str(t2))
    assert (first.returncode, again.returncode) == (0, 0), again.stderr
    assert first.stdout == again.stdout == LINE_OUT
    # The same run, event for event; only the name of what read the sensors differs (the recording).
    same = [line.replace('"RecordedSensors"', '"Line"') for line in t2.read_text().splitlines()]
    assert t1.read_text().splitlines() == same


def test_a_missing_simulator_is_one_clear_error_at_the_import_line():
    proc = _profeta("run", str(DATA / "missing.pfa"))
    assert proc.returncode == 3 and proc.stdout == ""
    assert "missing.pfa:2:6: error: importing `missing_world` failed: the simulator no-such-simulator is not installed" in proc.stderr
    assert 'pip install "profeta_lang[sim]"' in proc.stderr and "Traceback" not in proc.stderr


def test_render_writes_png_frames_of_the_world(tmp_path):
    pytest.importorskip("PIL") if not os.environ.get("CI") else None
    frames = tmp_path / "frames"
    proc = _profeta("run", "--render", str(frames), str(LINE))
    assert proc.returncode == 0 and proc.stdout == LINE_OUT, proc.stderr
    assert sorted(p.name for p in frames.iterdir()) == [f"frame-{i:04d}.png" for i in range(1, 12)]  # reset + 10 steps


def test_an_environment_without_a_step_time_is_told_so():
    class NoDt(_Count):
        dt = None

    sim = Sim(NoDt)
    eng = Engine(clock=VirtualClock())
    with pytest.raises(ValueError, match="give Sim"):
        sim.world_for(eng)
