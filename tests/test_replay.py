"""Record a run's external input (``--record``), replay it (``--replay``): same decisions, same log.

The forklift of the paper, recorded on a scenario and replayed, must print
the identical log (the golden one) and make the identical decisions (its
JSON trace, sensor lines aside: on replay the readings come from the
recording). A program whose sensor reads random numbers replays to the same
output although the sensor would now read others.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from profeta_lang.cli import main
from profeta_lang.replay import RECORD_FORMAT, load_recording
from profeta_lang.replay.recorder import _encode
from profeta_lang.replay.values import _decode

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden"


def _profeta(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    full = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", *args], capture_output=True, text=True,
                          cwd=ROOT, env=full, timeout=120)


def _decisions(path: Path) -> list[dict]:
    return [r for r in map(json.loads, path.read_text(encoding="utf-8").splitlines()) if r["kind"] != "sensor"]


def test_forklift_replay_gives_the_identical_log_and_decisions(tmp_path):
    rec, t1, t2 = tmp_path / "run.rec.gz", tmp_path / "t1.jsonl", tmp_path / "t2.jsonl"
    env = {"PROFETA_SCENARIO": "one_pallet"}
    first = _profeta("run", "programs/forklift.pfa", "--record", str(rec), "--trace-json", str(t1), env=env)
    assert first.returncode == 0, first.stderr
    assert first.stdout == (GOLDEN / "forklift" / "one_pallet.out").read_text(encoding="utf-8")
    again = _profeta("run", "programs/forklift.pfa", "--replay", str(rec), "--trace-json", str(t2), env=env)
    assert again.returncode == 0, again.stderr
    assert again.stdout == first.stdout  # byte for byte
    assert _decisions(t2) == _decisions(t1)
    # Cut short (a crash, a copy stopped half-way): the complete part replays to the start of the same log.
    cut = tmp_path / "cut.rec.gz"
    cut.write_bytes(rec.read_bytes()[: rec.stat().st_size // 2])
    part = _profeta("run", "programs/forklift.pfa", "--replay", str(cut), env=env)
    assert part.returncode == 124 and "Traceback" not in part.stderr
    assert f"profeta: warning: {cut}: the recording is cut short (the compressed data stops early" in part.stderr
    assert "the recording ends after cycle" in part.stderr and "(it is cut short)" in part.stderr
    assert part.stdout and first.stdout.startswith(part.stdout) and len(part.stdout) < len(first.stdout)


_NOISY = '''
import random
from profeta_lang import Sensor, Reactor, Belief

class reading(Reactor):
    pass

class NoisySensor(Sensor):
    """Reads a random number each cycle, five times: a replay must not depend on it."""
    def __init__(self):
        self.left = 5
    def sense(self):
        if self.left == 0:
            return None
        self.left -= 1
        return reading(round(random.random(), 6))
'''

_PROGRAM = '''import noisy
goal finish/0
belief seen/1

+reading("V") / (lambda: V > 0.5) >> [ show_line("high", "V"), +seen("V") ]
+reading("V") >> [ show_line("low", "V"), +seen("V") ]
+seen("V") / (lambda: len(list(range(1))) == 1) >> [ show_line("noted", "V") ]

sensor NoisySensor()
option virtual_time = True
'''


def test_replay_uses_the_recorded_readings_not_new_ones(tmp_path, monkeypatch, capsys):
    (tmp_path / "noisy.py").write_text(_NOISY, encoding="utf-8")
    prog = tmp_path / "noisy.pfa"
    prog.write_text(_PROGRAM, encoding="utf-8")
    rec = tmp_path / "noisy.rec"
    assert main(["run", str(prog), "--record", str(rec), "--max-cycles", "30"]) == 124
    first = capsys.readouterr().out
    assert first.count("noted") == 5
    assert main(["run", str(prog), "--replay", str(rec)]) == 124  # it ends as the recorded run did
    assert capsys.readouterr().out == first
    assert main(["run", str(prog), "--replay", str(rec), "--no-sensors"]) == 124
    assert capsys.readouterr().out == first
    recording = load_recording(str(rec))
    assert recording.header["format"] == RECORD_FORMAT
    assert recording.last_cycle == 30
    assert sum(len(v) for v in recording.readings.values()) == 5


def test_replay_keeps_cycles_and_virtual_times(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    rec, t1, t2 = tmp_path / "r", tmp_path / "t1", tmp_path / "t2"
    assert main(["run", "tests/golden/trace/kinds.pfa", "--record", str(rec), "--trace-json", str(t1)]) == 0
    assert main(["run", "tests/golden/trace/kinds.pfa", "--replay", str(rec), "--trace-json", str(t2)]) == 0
    assert t1.read_text(encoding="utf-8") == t2.read_text(encoding="utf-8")


def test_values_round_trip():
    for v in [1, 2.5, "a", None, True, (1, (2, "x")), [1, [2, (3,)]], float("inf")]:
        assert _decode(json.loads(json.dumps(_encode(v)))) == v


def test_a_bad_recording_is_one_line_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.rec"
    bad.write_text('{"format": "something else"}\n', encoding="utf-8")
    hello = str(ROOT / "tests" / "data" / "pfa" / "examples" / "hello.pfa")
    assert main(["run", hello, "--replay", str(bad)]) == 3
    err = capsys.readouterr().err
    assert "bad.rec:1: not a recording" in err and "Traceback" not in err
    assert main(["run", hello, "--replay", str(tmp_path / "missing.rec")]) == 3
    assert "cannot read the recording" in capsys.readouterr().err


_TICKS = '''
import random
from profeta_lang import AsyncSensor, Sensor, Reactor

class tick(Reactor):
    pass

class Ticker(AsyncSensor):
    """Periodic: polled by the engine every 0.25 s of virtual time."""
    period = 0.25
    def __init__(self):
        self.n = 0
    def sense(self):
        self.n += 1
        return tick(self.n, round(random.random(), 3)) if self.n <= 6 else None

class Every17(Sensor):
    def __init__(self):
        self.n = 0
    def sense(self):
        self.n += 1
        return tick(-self.n, round(random.random(), 3)) if self.n % 17 == 0 and self.n < 100 else None
'''


def test_periodic_and_polled_sensors_replay_in_the_recorded_order(tmp_path, capsys):
    (tmp_path / "ticks.py").write_text(_TICKS, encoding="utf-8")
    prog = tmp_path / "ticks.pfa"
    prog.write_text('import ticks\n+tick("N", "V") / (lambda: V > 0.5) >> [ show_line("big", "N") ]\n'
                    '+tick("N", "_") >> [ show_line("small", "N") ]\n'
                    "sensor Ticker()\nsensor Every17()\noption virtual_time = True\n", encoding="utf-8")
    rec, t1, t2 = tmp_path / "r", tmp_path / "t1", tmp_path / "t2"
    assert main(["run", str(prog), "--until", "2", "--record", str(rec), "--trace-json", str(t1)]) == 124
    first = capsys.readouterr().out
    assert first.count("\n") == 6 + 5
    assert main(["run", str(prog), "--replay", str(rec), "--trace-json", str(t2)]) == 124
    assert capsys.readouterr().out == first
    assert _decisions(t2) == _decisions(t1)


_REAL_TICKS = '''
import random
from profeta_lang import AsyncSensor, Sensor, Reactor

class tick(Reactor):
    pass

class Ticker(AsyncSensor):
    """Periodic on its own thread (real clock): its readings arrive with the external input."""
    period = 0.004
    def __init__(self):
        self.n = 0
    def sense(self):
        self.n += 1
        return tick(self.n, round(random.random(), 3)) if self.n <= 8 else None

class Every3(Sensor):
    def __init__(self):
        self.n = 0
    def sense(self):
        self.n += 1
        return tick(-self.n, round(random.random(), 3)) if self.n % 3 == 0 and self.n < 30 else None
'''


def test_async_sensor_readings_on_the_real_clock_are_recorded_and_replayed(tmp_path, capsys):
    (tmp_path / "realticks.py").write_text(_REAL_TICKS, encoding="utf-8")
    prog = tmp_path / "realticks.pfa"
    prog.write_text('import realticks\n+tick(8, "_") >> [ show_line("last"), halt() ]\n'
                    '+tick("N", "V") / (lambda: V > 0.5) >> [ show_line("big", "N") ]\n'
                    '+tick("N", "_") >> [ show_line("small", "N") ]\n'
                    "sensor Ticker()\nsensor Every3()\n", encoding="utf-8")
    rec, t1, t2 = tmp_path / "r", tmp_path / "t1", tmp_path / "t2"
    assert main(["run", str(prog), "--real-time", "--timeout", "30", "--record", str(rec), "--trace-json", str(t1)]) == 0
    first = capsys.readouterr()
    assert "last" in first.out and "not recorded" not in first.err
    assert any('"input":"sense"' in line for line in rec.read_text(encoding="utf-8").splitlines())
    assert main(["run", str(prog), "--replay", str(rec), "--trace-json", str(t2)]) == 0
    assert capsys.readouterr().out == first.out

    def decisions(path: Path) -> list[dict]:
        keep = {"event", "plan", "no_plan", "step", "belief_added", "belief_removed", "stage", "halt"}
        records = map(json.loads, path.read_text(encoding="utf-8").splitlines())
        return [{k: v for k, v in r.items() if k != "time"} for r in records if r["kind"] in keep]

    assert decisions(t2) == decisions(t1)


_NOTIFY = '''
from profeta_lang import Action, AsyncAction, Reactor

class done(Reactor):
    pass

class note_inline(Action):
    def execute(self):
        self.engine.assert_belief(done("inline", self[0]))

class note_async(AsyncAction):
    def execute(self):
        self.engine.assert_belief(done("async", self[0]))
'''


def test_input_an_action_sends_is_not_recorded_so_replay_does_not_apply_it_twice(tmp_path, capsys):
    # Replay runs the actions again, so what they send is the program's own
    # doing, not outside input: recorded, it would reach the engine twice
    # (a reactor, removed after its event, would then be handled twice).
    (tmp_path / "notify_actions_replay.py").write_text(_NOTIFY.replace("notify_actions", "x"), encoding="utf-8")
    prog = tmp_path / "notify.pfa"
    prog.write_text("import notify_actions_replay\ngoal main/0\n"
                    'main() >> [ note_inline(1), note_async(2) ]\n'
                    '+done("How", "N") >> [ show_line("done", "How", "N") ]\n'
                    "achieve main()\n", encoding="utf-8")
    rec = tmp_path / "notify.rec"
    for clock in ("--real-time", "--virtual-time"):
        assert main(["run", str(prog), clock, "--until-idle", "--record", str(rec)]) == 0
        first = capsys.readouterr().out.splitlines()
        assert sorted(first) == ["done async 2", "done inline 1"]
        assert not any('"name":"done"' in line for line in rec.read_text(encoding="utf-8").splitlines())
        assert main(["run", str(prog), "--replay", str(rec)]) == 0
        assert sorted(capsys.readouterr().out.splitlines()) == sorted(first)
