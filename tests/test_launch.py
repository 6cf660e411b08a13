"""One way to start a program (``profeta_lang.launch``), and stepping that moves virtual time."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path

from profeta_lang import VirtualClock
from profeta_lang.core.clock import RealClock
from profeta_lang.launch import build_engine, run_limits, uses_virtual_time
from profeta_lang.pfa import compile_file
from profeta_lang.views.trace import JsonTrace

ROOT = Path(__file__).resolve().parent.parent

TICKER = """
singleton ticks/1
goal tick/0
option virtual_time = True
option poll_period = 0.25
option max_cycles = 7

class Ticker(Sensor):
    def sense(self):
        return None

tick() >> [ show_line("tick") ]
sensor Ticker()
achieve tick()
"""


def _program(text: str, tmp_path: Path):
    path = tmp_path / "ticker.pfa"
    path.write_text(text, encoding="utf-8")
    compiled = compile_file(str(path))
    assert compiled.program is not None, compiled.diagnostics
    return path, compiled.program


def test_build_engine_applies_the_programs_options(tmp_path):
    _, program = _pfa_with_sensor(tmp_path)
    engine = build_engine(program)
    assert isinstance(engine.clock, VirtualClock)
    assert engine.poll_period == 0.25
    assert run_limits(program) == {"max_cycles": 7, "wall_timeout": None}
    assert run_limits(program, max_cycles=3, wall_timeout=2.0) == {"max_cycles": 3, "wall_timeout": 2.0}
    assert isinstance(build_engine(program, virtual=False).clock, RealClock)
    assert uses_virtual_time(None) is False and uses_virtual_time(None, default=True) is True


def _pfa_with_sensor(tmp_path: Path) -> tuple[Path, object]:
    (tmp_path / "ticker_io.py").write_text(
        "from profeta_lang import Sensor\nclass Ticker(Sensor):\n    def sense(self):\n        return None\n",
        encoding="utf-8",
    )
    text = TICKER.replace("class Ticker(Sensor):\n    def sense(self):\n        return None\n", "from ticker_io import Ticker\n")
    return _program(text, tmp_path)


def test_the_same_program_gives_the_same_times_in_python_and_from_the_command_line(tmp_path):
    path, program = _pfa_with_sensor(tmp_path)
    engine = build_engine(program)
    out = io.StringIO()
    engine.add_observer(JsonTrace(out))
    engine.run(**run_limits(program))
    python_times = [r["time"] for r in map(json.loads, out.getvalue().splitlines()) if r["kind"] == "cycle"]
    cli_trace = tmp_path / "t.jsonl"
    proc = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", str(path), "--trace-json", str(cli_trace)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 124, proc.stderr  # option max_cycles = 7
    cli_times = [r["time"] for r in map(json.loads, cli_trace.read_text().splitlines()) if r["kind"] == "cycle"]
    assert python_times == cli_times == [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5]


def test_r16_stepping_moves_virtual_time_as_a_run_does(tmp_path):
    _, program = _pfa_with_sensor(tmp_path)
    stepped, ran = build_engine(program), build_engine(program)
    t1, t2 = io.StringIO(), io.StringIO()
    stepped.add_observer(JsonTrace(t1))
    ran.add_observer(JsonTrace(t2))
    for _ in range(6):
        stepped.step()
    ran.run(max_cycles=6)
    assert t1.getvalue() == t2.getvalue()
    assert stepped.clock.now() == ran.clock.now() == 1.5


def test_step_without_advancing_keeps_the_clock(tmp_path):
    _, program = _pfa_with_sensor(tmp_path)
    engine = build_engine(program)
    for _ in range(4):
        engine.step(advance_time=False)
    assert engine.clock.now() == 0.0 and engine.cycle == 4
