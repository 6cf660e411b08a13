"""``profeta run --inspect`` and ``profeta inspect RECORDING PROGRAM`` as a user runs them: a process,
its page's address on stderr, the page's routes, Ctrl-C to leave, the exit status."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import urllib.request
from pathlib import Path

import pytest

if os.environ.get("CI") != "true":
    pytest.importorskip("starlette")
    pytest.importorskip("uvicorn")

ROOT = Path(__file__).resolve().parents[1]
HELLO = ROOT / "programs" / "hello.pfa"
_OPENER = urllib.request.build_opener(urllib.request.ProxyHandler({}))  # loopback: never through a proxy


def _profeta(*argv: str, cwd: Path | None = None) -> subprocess.Popen:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "profeta_lang.cli", *argv], cwd=cwd or ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _url(proc: subprocess.Popen) -> str:
    """The page's address, from the line the command prints first on stderr."""
    said = ""
    for _ in range(50):
        line = proc.stderr.readline()
        said += line
        found = re.search(r"inspector at (http://127\.0\.0\.1:\d+/\S*)", line)
        if found:
            return found.group(1).rstrip("/")
        if not line:
            break
    raise AssertionError("no address said:\n" + said)


def _get(url: str, route: str) -> dict:
    with _OPENER.open(url + route, timeout=10) as answer:
        return json.loads(answer.read())


def _post(url: str, body: dict) -> dict:
    request = urllib.request.Request(url + "/api/control", data=json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"})
    with _OPENER.open(request, timeout=10) as answer:
        return json.loads(answer.read())


def _wait_for(predicate, what: str, seconds: float = 20.0):
    import time

    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"never: {what}")


def _leave(proc: subprocess.Popen) -> tuple[int, str, str]:
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    return proc.returncode, out, err


def test_run_inspect_serves_the_page_and_stays_open_after_the_run_until_ctrl_c():
    proc = _profeta("run", "--inspect", "0", "--inspect-speed", "0", str(HELLO))
    try:
        url = _url(proc)
        page = _OPENER.open(url + "/", timeout=10).read().decode()
        assert "<html" in page.lower()
        overview = _wait_for(lambda: (o := _get(url, "/api/overview"))["ended"] and o, "the run ends")
        assert overview["ended"] == "halted"
        assert [a["name"] for a in overview["agents"]] == ["hello"]
        assert _get(url, "/api/static/hello")["plans"][0]["text"].startswith("main() >>")
        line = _wait_for(proc.stderr.readline, "the linger line")
        assert "the run ended (halted); the inspector stays open at" in line
    finally:
        code, out, err = _leave(proc)
    assert out == "Hello world\n"
    assert code == 0, err  # the run's own status: leaving the page is not how the run ended


def test_run_inspect_paused_steps_and_takes_a_command_from_the_page(tmp_path):
    program = tmp_path / "door.pfa"
    program.write_text('belief door/1\n+door("shut") >> [ halt(3) ]\n+door("D") >> [ show_line("door", "D") ]\n')
    proc = _profeta("run", "-q", "--inspect", "0", "--inspect-paused", str(program), cwd=tmp_path)
    try:
        url = _url(proc)
        assert _get(url, "/api/overview")["paused"] is True
        stepped = _post(url, {"do": "step", "cycles": 1})
        assert stepped["ok"] and stepped["cycle"] == 1
        bad = _post(url, {"do": "command", "agent": "door", "line": "+door(open"})
        assert not bad["ok"] and bad["error"].startswith("<inspector>:1:") and "^" in bad["error"]
        assert _post(url, {"do": "command", "agent": "door", "line": '+door("open")'})["ok"]
        assert _post(url, {"do": "step", "cycles": 2})["ok"]
        beliefs = [b["text"] for b in _get(url, "/api/state/door")["beliefs"]]
        assert beliefs == ['door("open")']
        assert _post(url, {"do": "command", "agent": "door", "line": '+door("shut")'})["ok"]
        assert _post(url, {"do": "resume"})["ok"]
        _wait_for(lambda: _get(url, "/api/overview")["ended"], "halt(3)")
    finally:
        code, out, err = _leave(proc)
    assert out == "door open\n"
    assert code == 3, err  # halt(3)


def test_inspect_serves_a_recording_from_cycle_1(tmp_path):
    recording = tmp_path / "run.jsonl"
    made = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "--record", str(recording), str(HELLO)],
                          capture_output=True, text=True, timeout=60)
    assert made.returncode == 0, made.stderr
    proc = _profeta("inspect", str(recording), str(HELLO), "--at", "0")
    try:
        url = _url(proc)
        overview = _get(url, "/api/overview")
        assert overview["mode"] == "recording" and overview["agents"][0]["first_cycle"] <= 1
        assert _get(url, "/api/state/hello?cycle=1")["cycle"] == 1
        refused = _post(url, {"do": "resume"})
        assert not refused["ok"] and "recording" in refused["error"]
    finally:
        code, _, err = _leave(proc)
    assert code == 0, err


@pytest.mark.parametrize("argv, says", [
    (["--inspect", "99999"], "expected [HOST:]PORT with PORT a number from 0 to 65535"),
    (["--inspect", "0.0.0.0:0"], "needs --inspect-token TOKEN"),
    (["--inspect", "0", "--inspect-speed", "-1"], "--inspect-speed must be 0"),
    (["--inspect", "0", "--replay", "run.jsonl"], "to inspect a recording: profeta inspect run.jsonl"),
])
def test_run_inspect_refuses_what_it_cannot_do_in_one_line(argv, says):
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", *argv, str(HELLO)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert says in done.stderr and "Traceback" not in done.stderr
    assert done.stderr.count("\n") == 1


def test_run_inspect_of_jason_agents_says_it_is_not_there_yet(tmp_path):
    agent = tmp_path / "a.asl"
    agent.write_text('!start.\n+!start <- .print("hi").\n')
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "--inspect", "0", str(agent)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "does not show Jason's .asl agents yet" in done.stderr


def test_without_the_inspect_extra_the_command_says_what_to_install(monkeypatch, capsys):
    import importlib.util

    from profeta_lang.cli import run_inspect

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "uvicorn" else real(name, *a))
    assert run_inspect.inspector_missing() is True
    assert 'pip install "profeta_lang[inspect]"' in capsys.readouterr().err


def test_ctrl_c_while_the_program_runs_stops_it_and_the_page_with_exit_130():
    fleet = ["r1=programs/fleet_forklift.pfa", "r2=programs/fleet_forklift.pfa", "programs/fleet_dispatcher.pfa"]
    proc = _profeta("run", "-q", "--inspect", "0", "--inspect-speed", "1", *fleet)
    try:
        url = _url(proc)
        overview = _wait_for(lambda: (o := _get(url, "/api/overview"))["agents"][0]["cycle"] > 0 and o, "cycles")
        assert [a["name"] for a in overview["agents"]] == ["r1", "r2", "dispatcher"]  # (its `option name`)
        assert overview["running"] and not overview["ended"]
    finally:
        code, _, err = _leave(proc)
    assert code == 130, err
    assert "Traceback" not in err and err.strip().endswith("profeta: interrupted")
