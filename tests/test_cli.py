"""The `profeta` command: run, check, fmt, exit codes and output streams."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.cli import EXIT_FINDINGS, EXIT_LIMIT, EXIT_LOAD, EXIT_OK, main

DATA = Path(__file__).parent / "data" / "pfa"
EXAMPLES = DATA / "examples"


def _write(tmp_path: Path, text: str, name: str = "prog.pfa") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_run_hello_halts_with_exit_0(capsys):
    assert main(["run", str(EXAMPLES / "hello.pfa")]) == EXIT_OK
    out = capsys.readouterr()
    assert out.out == "hello, world\n"


def test_run_tutorial_examples(capsys):
    assert main(["run", str(EXAMPLES / "countdown.pfa")]) == EXIT_OK
    assert capsys.readouterr().out == "3\n2\n1\nlift-off\n"
    assert main(["run", str(EXAMPLES / "stages.pfa"), "-q"]) == EXIT_OK
    assert capsys.readouterr().out == "in a\nin b\n"


def test_run_module_next_to_the_file(capsys):
    code = main(["run", str(EXAMPLES / "beeper.pfa"), "--max-cycles", "20", "--virtual-time", "-q"])
    assert code == EXIT_LIMIT
    out = capsys.readouterr()
    assert out.out.count("beep once\npressed\n") == 3
    assert "20 cycles" in out.err


def test_run_load_error_exit_code_and_stderr(tmp_path, capsys):
    path = _write(tmp_path, "goal g/0\ng() >> [ nope() ]\n")
    assert main(["run", path]) == EXIT_LOAD
    out = capsys.readouterr()
    assert out.out == ""
    assert "prog.pfa:2:10: error: unknown name `nope`" in out.err
    assert "Traceback" not in out.err


def test_run_verbose_traces_on_stderr(capsys):
    assert main(["run", str(EXAMPLES / "hello.pfa"), "-v"]) == EXIT_OK
    out = capsys.readouterr()
    assert out.out == "hello, world\n"
    assert 'step  show_line("hello,", "world")' in out.err


def test_run_until_idle(tmp_path, capsys):
    path = _write(tmp_path, 'goal g/0\ng() >> [ show_line("once") ]\nachieve g()\n')
    assert main(["run", path, "--until-idle"]) == EXIT_OK
    assert capsys.readouterr().out == "once\n"


def test_check_clean_and_dirty(tmp_path, capsys):
    assert main(["check", str(EXAMPLES / "hello.pfa")]) == EXIT_OK
    assert capsys.readouterr().out == ""
    bad = _write(tmp_path, 'belief b/1\n+b("X") [ show_line("X") ]\n+c() >> []\n')
    assert main(["check", bad]) == EXIT_FINDINGS
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].endswith("prog.pfa:2:9: error: expected `>>` or `/` after the trigger, found `[`")
    assert lines[1] == '    +b("X") [ show_line("X") ]'
    assert lines[2] == "            ^"
    assert "prog.pfa:3:2: error: unknown name `c`" in out
    assert out.rstrip().endswith("2 errors, 0 warnings")


def test_check_warnings_only_exit_0_unless_werror(tmp_path, capsys):
    path = _write(tmp_path, 'belief b/2\n+b("X", "Y") >> [ show_line("X") ]\n')
    assert main(["check", path]) == EXIT_OK
    assert 'warning: variable "Y" is bound here but never used' in capsys.readouterr().out
    assert main(["check", "--werror", path]) == EXIT_FINDINGS


def test_check_json(tmp_path, capsys):
    path = _write(tmp_path, "goal g/0\ng() >> [ set_stage(\"nowhere\") ]\nachieve g()\n")
    assert main(["check", "--format", "json", path]) == EXIT_FINDINGS
    payload = json.loads(capsys.readouterr().out)
    assert payload["errors"] == 1
    (d,) = payload["diagnostics"]
    assert (d["line"], d["column"], d["severity"]) == (2, 10, "error")
    assert d["message"] == 'there is no stage "nowhere"'


def test_check_several_files_and_missing_file(tmp_path, capsys):
    good = str(EXAMPLES / "hello.pfa")
    assert main(["check", good, str(tmp_path / "missing.pfa")]) == EXIT_FINDINGS
    assert "no such file" in capsys.readouterr().out


def test_fmt_check_and_rewrite(tmp_path, capsys):
    path = _write(tmp_path, 'goal g/0\ng()>>[show_line( 1 )]\n')
    assert main(["fmt", "--check", path]) == EXIT_FINDINGS
    assert Path(path).read_text() == 'goal g/0\ng()>>[show_line( 1 )]\n'
    assert main(["fmt", path]) == EXIT_OK
    assert Path(path).read_text() == "goal g/0\ng() >> [ show_line(1) ]\n"
    assert main(["fmt", "--check", path]) == EXIT_OK


def test_version_and_usage(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("profeta ")
    assert main([]) == 2
    assert main(["run"]) == 2


def test_console_script_from_another_folder(tmp_path):
    """The installed (or checked-out) package finds its grammar from any folder."""
    env = dict(os.environ)
    repo = Path(__file__).resolve().parent.parent
    env["PYTHONPATH"] = str(repo) + os.pathsep + env.get("PYTHONPATH", "")
    shutil.copy(EXAMPLES / "hello.pfa", tmp_path / "hello.pfa")
    proc = subprocess.run(
        [sys.executable, "-m", "profeta_lang.cli", "run", "hello.pfa"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "hello, world\n"


def test_ctrl_c_stops_cleanly(tmp_path):
    import signal
    import time

    # It says "ready" from its first cycle, so the signal comes once the run is under way: a fixed sleep
    # sent it during the imports on a loaded host, where Python's own handler printed a traceback.
    (tmp_path / "spin.pfa").write_text('goal g/0\ng() >> [ show_line("ready") ]\nachieve g()\n')
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parent.parent) + os.pathsep + env.get("PYTHONPATH", "")
    proc = subprocess.Popen(
        [sys.executable, "-m", "profeta_lang.cli", "run", "spin.pfa"],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(0.2)  # idle now, waiting for input that never comes
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 130
    assert "Traceback" not in err and "interrupted" in err


def test_run_halt_status(tmp_path, capsys):
    path = _write(tmp_path, "goal g/0\ng() >> [ halt(7) ]\nachieve g()\n")
    assert main(["run", path]) == 7


def test_fmt_diff_shows_what_would_change_and_writes_nothing(tmp_path, capsys):
    text = 'goal g/0\ng()>>[show_line( 1 )]\n'
    path = _write(tmp_path, text)
    assert main(["fmt", "--diff", path]) == EXIT_FINDINGS
    assert Path(path).read_text() == text
    out = capsys.readouterr().out
    assert out.splitlines() == [
        f"--- {path}", f"+++ {path} (formatted)", "@@ -1,2 +1,2 @@", " goal g/0",
        "-g()>>[show_line( 1 )]", "+g() >> [ show_line(1) ]",
    ]
    assert main(["fmt", "--check", "--diff", path]) == EXIT_FINDINGS
    assert capsys.readouterr().out == out
    assert main(["fmt", path]) == EXIT_OK
    capsys.readouterr()
    assert main(["fmt", "--diff", path]) == EXIT_OK
    assert capsys.readouterr().out == ""


BROKEN_SENSOR = """\
from eyes import Eyes
belief seen/1
sensor Eyes()
option virtual_time = True
+seen("X") >> [ show_line("saw", "X") ]
"""


def test_run_fail_fast_stops_at_the_first_failure_with_its_diagnostic(tmp_path, capsys, monkeypatch):
    (tmp_path / "eyes.py").write_text(
        "from profeta_lang import Sensor\n\nclass Eyes(Sensor):\n    def sense(self):\n"
        "        raise OSError('camera unplugged')\n", encoding="utf-8")
    path = _write(tmp_path, BROKEN_SENSOR)
    monkeypatch.syspath_prepend(str(tmp_path))
    # R22: without it, a failing sensor is reported once and the run goes on, here to the cycle limit
    assert main(["run", path, "--max-cycles", "50"]) == EXIT_LIMIT
    assert capsys.readouterr().err.count("error: sensor Eyes raised") == 1
    assert main(["run", path, "--fail-fast"]) == EXIT_FINDINGS
    err = capsys.readouterr().err.splitlines()
    assert err[0].endswith("error: sensor Eyes raised OSError: camera unplugged") and err[0].startswith(str(tmp_path))
    assert err[-1] == "profeta: stopped at the first failure (--fail-fast)"
    assert sum("error:" in line for line in err) == 1
    # a failure a -g plan handles is the program's own business: the run goes on
    handled = _write(tmp_path, 'goal g/0\ng() >> [ fail() ]\n-g() >> [ show_line("handled"), halt(5) ]\nachieve g()\n',
                     "handled.pfa")
    assert main(["run", handled, "--fail-fast"]) == 5
    assert capsys.readouterr().out == "handled\n"


def test_run_fail_fast_stops_a_system_and_is_refused_where_it_cannot_work(tmp_path, capsys):
    one = _write(tmp_path, 'goal g/0\ng() >> [ "X = 1 // 0" ]\nachieve g()\n', "one.pfa")
    two = _write(tmp_path, 'reactor never/0\n+never() >> [ show_line("no") ]\n', "two.pfa")
    assert main(["run", one, two, "--fail-fast", "--real-time"]) == EXIT_FINDINGS
    err = capsys.readouterr().err
    assert "[one] ZeroDivisionError" in err or "[one] statement" in err
    assert err.endswith("profeta: stopped at the first failure (--fail-fast)\n")
    assert main(["run", one, "--fail-fast", "--replay", str(tmp_path / "r.jsonl")]) == 2
    assert capsys.readouterr().err == "profeta: --fail-fast does not go with --replay: a replay runs its recording to the end\n"


def test_check_names_an_included_file_relative_as_the_main_file_is(tmp_path, capsys, monkeypatch):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "lib.pfa").write_text("belief fetched/2\nbelief x/1\nbelief x/2\n", encoding="utf-8")
    (tmp_path / "inc" / "main.pfa").write_text('include "lib.pfa"\naccept tell fetched/3\n', encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    assert main(["check", "inc/main.pfa"]) == EXIT_FINDINGS
    out = capsys.readouterr().out
    assert "inc/lib.pfa:3:8: error: `x` was declared with 1 argument at inc/lib.pfa:2:8; here with 2" in out
    assert "hint: see its declaration at inc/lib.pfa:1:8" in out
    assert str(tmp_path) not in out
    # given as an absolute path, the main file's includes are named absolute too
    assert main(["check", str(tmp_path / "inc" / "main.pfa")]) == EXIT_FINDINGS
    assert f"at {tmp_path / 'inc' / 'lib.pfa'}:1:8" in capsys.readouterr().out
