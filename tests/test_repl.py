"""``profeta repl`` driven through piped input, against expected transcripts.

Each ``tests/golden/repl/<name>.in`` is a session: its first line
``# args: ...`` gives the command line after ``profeta repl``, the rest is
typed at the prompt. The whole output (each command echoed after ``> ``,
the program's own output in between) must equal ``<name>.out``.
Regenerate after an intended change (then review the diff)::

    PROFETA_REGEN_GOLDEN=1 .venv/bin/python -m pytest tests/test_repl.py
"""

from __future__ import annotations

import io
import os
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.cli import main
from profeta_lang.repl import Session

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "repl"
REGEN = os.environ.get("PROFETA_REGEN_GOLDEN") == "1"
CASES = sorted(p.stem for p in GOLDEN.glob("*.in"))


def _session_text(name: str) -> tuple[list[str], str]:
    text = (GOLDEN / f"{name}.in").read_text(encoding="utf-8")
    first, _, rest = text.partition("\n")
    assert first.startswith("# args:"), f"{name}.in must start with '# args: ...'"
    return shlex.split(first[len("# args:"):]), rest


@pytest.mark.parametrize("name", CASES)
def test_repl_transcript(name, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    warehouse = sys.modules.get("warehouse")
    if warehouse is not None:  # the forklift's simulated world lives in its module: start afresh
        warehouse.reset_world()
    args, script = _session_text(name)
    monkeypatch.setattr(sys, "stdin", io.StringIO(script))
    assert main(["repl", *args]) == 0
    out = capsys.readouterr()
    assert "Traceback" not in out.out + out.err
    expected = GOLDEN / f"{name}.out"
    if REGEN:
        expected.write_text(out.out, encoding="utf-8")
    assert out.out == expected.read_text(encoding="utf-8"), f"{name}.out differs (PROFETA_REGEN_GOLDEN=1 to update)"


def test_repl_piped_through_the_command(tmp_path):
    """The real console script, input piped: plain text, program output in order, Ctrl-D (EOF) ends it."""
    script = "+x(1)\nstep\nkb\n"
    proc = subprocess.run(
        [sys.executable, "-m", "profeta_lang.cli", "repl", "tests/data/pfa/examples/hello.pfa", "--virtual-time"],
        input=script, capture_output=True, text=True, cwd=ROOT, timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("loaded tests/data/pfa/examples/hello.pfa: 1 plan")
    assert "hello, world" in lines
    assert lines.index("hello, world") < lines.index("> kb")
    assert "x(1)    belief" in lines


def test_every_bad_line_leaves_the_session_going():
    out: list[str] = []
    s = Session(out.append, virtual=True)
    for line in ["+", "-", "!", "+(", "kb (", ")", "+a(1", "+b(1, [2, (3,)])", "+b(1)", "kb"]:
        assert s.execute(line) is True
    assert "b(1, [2, (3,)])  belief" not in out  # queued, not yet applied
    s.execute("step")
    s.execute("kb")
    assert "b(1, [2, (3,)])  belief" in out
    assert all("Traceback" not in line for line in out)


def test_completion_words_cover_commands_beliefs_goals_actions_and_stages(monkeypatch):
    monkeypatch.chdir(ROOT)
    out: list[str] = []
    s = Session(out.append, virtual=True)
    s.load("programs/forklift.pfa")
    words = s.completions()
    for w in ("kb", "intentions", "pallet", "moving_to", "pick_new_pallet", "drive_to", "stop_robot", "area-scan"):
        assert w in words


def test_repl_record_then_replay_gives_the_same_decisions(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    rec = tmp_path / "session.jsonl"
    script = "+limit(1)\ncount_down(3)\nstep 6\n"
    monkeypatch.setattr(sys, "stdin", io.StringIO(script))
    trace1 = tmp_path / "t1.jsonl"
    assert main(["repl", "tests/data/pfa/examples/countdown.pfa", "--virtual-time", "--record", str(rec)]) == 0
    session_out = capsys.readouterr().out.splitlines()
    shown = [line for line in session_out if line in ("3", "2", "1", "lift-off")]
    assert shown == ["3", "2", "1", "lift-off"]
    assert main(["run", "tests/data/pfa/examples/countdown.pfa", "--replay", str(rec), "--trace-json", str(trace1)]) == 0
    replayed = capsys.readouterr().out
    assert replayed == "3\n2\n1\nlift-off\n"


def test_a_program_that_fails_to_load_or_to_run_leaves_the_session_going(tmp_path):
    (tmp_path / "broken.py").write_text(
        "from profeta_lang import Action, Sensor\n"
        "class Boom(Sensor):\n    def __init__(self):\n        raise OSError('no such device')\n"
        "class explode(Action):\n    def execute(self):\n        raise ValueError('bad wire')\n",
        encoding="utf-8",
    )
    (tmp_path / "unplugged.pfa").write_text("import broken\nsensor Boom()\n", encoding="utf-8")
    (tmp_path / "fragile.pfa").write_text("import broken\ngoal g/0\ng() >> [ explode() ]\n", encoding="utf-8")
    out: list[str] = []
    s = Session(out.append, virtual=True)
    s.execute("+keep(1)")
    s.execute("step")
    s.execute(f"load {tmp_path / 'unplugged.pfa'}")
    assert any("loading the program failed: OSError: no such device" in line for line in out)
    out.clear()
    s.execute("kb")
    assert "keep(1)  belief" in out  # the session kept its engine
    s.execute(f"load {tmp_path / 'fragile.pfa'}")
    s.execute("g()")
    out.clear()
    s.execute("step")
    text = "\n".join(out)
    assert "fragile.pfa:3:10: error: action explode raised ValueError: bad wire; goal g() fails" in text
    assert "1 cycle run" in text and "Traceback" not in text


def test_tab_completes_names_after_signs_and_in_patterns(monkeypatch):
    from prompt_toolkit.document import Document

    from profeta_lang.repl.terminal import name_completer

    monkeypatch.chdir(ROOT)
    s = Session(lambda _line: None, virtual=True)
    s.load("programs/forklift.pfa")
    complete = name_completer(s)

    def words(text: str) -> list[str]:
        return [c.text for c in complete.get_completions(Document(text), None)]

    assert words("+pal") == ["pallet", "pallet_type"]
    assert words("!pick_") == ["pick_new_pallet"]
    assert words("kb bring") == ["bring_to"]
    assert words("inten") == ["intentions"]
    assert words("to-d") == ["to-depot"]
    assert words("+pallet(1, ") == []


def test_step_with_seconds_runs_cycles_until_that_much_engine_time_has_passed(tmp_path, capsys):
    (tmp_path / "ticks.pfa").write_text(
        'reactor tick/0\ngoal go/0\noption virtual_time = True\noption poll_period = 0.5\n'
        'go() >> [ after(2, "tick") ]\n+tick() >> [ "T = now()", show_line("tick at", "T"), after(2, "tick") ]\n'
        'achieve go()\n', encoding="utf-8")
    out: list[str] = []
    s = Session(out.append, virtual=True)
    s.load(str(tmp_path / "ticks.pfa"))
    out.clear()
    s.execute("step 5s")
    assert s.engine.clock.now() == 5.0
    assert capsys.readouterr().out == "tick at 2.0\ntick at 4.0\n"  # what the program printed
    assert out[-1] == "3 cycles run; now cycle 3, t=5.000"
    assert out[-1].endswith("t=5.000")
    out.clear()
    s.execute("step 0.5s")
    assert s.engine.clock.now() == 5.5 and out[-1].endswith("t=5.500")
    for bad in ("step 0s", "step -1s", "step 5 s", "step xs", "step 5m"):
        out.clear()
        s.execute(bad)
        assert any("expected a number of cycles or of seconds: step N, step 5s" in line for line in out), (bad, out)
    assert s.engine.clock.now() == 5.5
