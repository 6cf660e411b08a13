"""A robot in the field: signals, blocked user code, hooks, idle CPU (R17-R22), in subprocesses.

The programs are in tests/data/field/, their misbehaving actions and sensors
in tests/data/field/field_world.py (steered by FIELD_* variables). Time
bounds here are generous upper bounds for "it stops at all", never targets.
"""

from __future__ import annotations

import gzip
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

FIELD = Path(__file__).parent / "data" / "field"
PROFETA = [sys.executable, "-m", "profeta_lang.cli"]


def _env(tmp_path, **extra):
    env = dict(os.environ, FIELD_LOG=str(tmp_path / "hooks.log"), PYTHONUNBUFFERED="1")
    env.update({k: str(v) for k, v in extra.items()})
    return env


def _start(args, env):
    return subprocess.Popen(PROFETA + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _wait_for_line(proc, text, timeout=30.0):
    """Read the child's stdout until a line holds ``text`` (the program is running by then)."""
    deadline = time.monotonic() + timeout
    seen = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        seen.append(line)
        if text in line:
            return
    raise AssertionError(f"{text!r} never came; stdout: {''.join(seen)!r}")


def _hooks(tmp_path):
    path = tmp_path / "hooks.log"
    return path.read_text().splitlines() if path.exists() else []


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
@pytest.mark.parametrize("suffix", [".jsonl", ".jsonl.gz"])
def test_signal_stops_at_once_finishes_the_recording_and_runs_stop_hooks(tmp_path, sig, code, suffix):
    # An AsyncAction sleeps 10 s and three AsyncSensors are blocked in sense() for 10 s.
    record = tmp_path / f"run{suffix}"
    env = _env(tmp_path, FIELD_SLEEP=10)
    proc = _start(["run", "--record", str(record), str(FIELD / "sleepy.pfa")], env)
    _wait_for_line(proc, "started")
    time.sleep(0.3)
    sent = time.monotonic()
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=30)
    took = time.monotonic() - sent
    assert proc.returncode == code, err
    assert took < 5.0, f"stopping took {took:.2f} s"  # about 0.4 s (the sensor threads get 0.3 s); generous for a loaded machine
    assert "Traceback" not in err
    assert ("terminated (SIGTERM)" if sig == signal.SIGTERM else "interrupted") in err
    # The motor driver and the session were released, in reverse order of starting.
    assert _hooks(tmp_path) == ["session open", "motor start", "motor forward", "motor stop", "session closed"]
    # The recording is whole (gzip trailer, end line) and replays.
    opener = gzip.open if suffix.endswith(".gz") else open
    with opener(record, "rt", encoding="utf-8") as f:
        last = json.loads(f.read().splitlines()[-1])
    assert last["outcome"] == ("terminated" if sig == signal.SIGTERM else "interrupted")
    replay = subprocess.run(PROFETA + ["run", "--replay", str(record), str(FIELD / "sleepy.pfa")],
                            capture_output=True, text=True, env=_env(tmp_path, FIELD_SLEEP=0), timeout=120)
    assert replay.returncode == code, replay.stderr
    assert replay.stdout == "started\n"
    assert "the recording ends after cycle" in replay.stderr and "Traceback" not in replay.stderr


def test_a_second_signal_forces_the_exit(tmp_path):
    env = _env(tmp_path)
    proc = _start(["run", str(FIELD / "hanging.pfa")], env)
    deadline = time.monotonic() + 30
    while "hanging start" not in _hooks(tmp_path) and time.monotonic() < deadline:
        time.sleep(0.02)  # loaded and running (it prints nothing): its start() hook has run
    proc.send_signal(signal.SIGINT)
    deadline = time.monotonic() + 20
    while "hanging stop" not in _hooks(tmp_path) and time.monotonic() < deadline:
        time.sleep(0.02)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 1.5  # the hook's 2 s limit was not waited out
    assert proc.returncode == 130
    assert "second signal: exiting at once" in err


def test_timeout_interrupts_an_action_that_blocks_the_engine(tmp_path):
    started = time.monotonic()
    out = subprocess.run(PROFETA + ["run", "--timeout", "1", str(FIELD / "blocking.pfa")], capture_output=True,
                         text=True, env=_env(tmp_path, FIELD_SLEEP=30), timeout=60)
    assert out.returncode == 124, out.stderr
    assert time.monotonic() - started < 15
    assert "time limit reached" in out.stderr and "Traceback" not in out.stderr
    assert out.stdout == ""


def test_timeout_and_max_cycles_stop_a_loop_inside_one_cycle(tmp_path):
    spin = tmp_path / "spin.pfa"
    spin.write_text('goal spin/1\nspin("N") >> [ "M = N + 1", spin("M") ]\nachieve spin(0)\n')
    out = subprocess.run(PROFETA + ["run", "--timeout", "1", str(spin)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 124 and "time limit reached" in out.stderr
    out = subprocess.run(PROFETA + ["run", "--cycle-step-limit", "100000", "--max-cycles", "3", str(spin)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 124
    assert "watchdog: cycle 1 ran" in out.stderr and f"{spin}:2:1" in out.stderr
    assert "stopped after 3 cycles" in out.stderr


def test_profeta_in_an_action_is_the_running_engine(tmp_path):
    out = subprocess.run(PROFETA + ["run", str(FIELD / "talk_back.pfa")], capture_output=True, text=True,
                         env=_env(tmp_path), timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "heard\n"


def test_a_waiting_program_uses_almost_no_cpu(tmp_path):
    # A sensor polled every 10 ms and a timer 60 s away, for 2 s of real time.
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(PROFETA + ["run", "--real-time", "--timeout", "2", str(FIELD / "idle.pfa")],
                         capture_output=True, text=True, env=_env(tmp_path), timeout=60)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert out.returncode == 124, out.stderr
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    # Start-up and compiling take about 0.3 s; 200 idle polls cost next to nothing. Spinning would take 2 s.
    assert cpu < 1.5, f"{cpu:.2f} s of CPU for 2 s of waiting"


def test_ctrl_c_in_the_repl_pauses_a_background_run(tmp_path):
    import pty
    import select

    master, slave = pty.openpty()
    env = dict(_env(tmp_path), TERM="xterm")
    proc = subprocess.Popen(PROFETA + ["repl", "--real-time", str(FIELD / "idle.pfa")], stdin=slave, stdout=slave,
                            stderr=slave, env=env, close_fds=True)
    os.close(slave)
    seen = b""

    def expect(text, timeout=30.0):
        nonlocal seen
        deadline = time.monotonic() + timeout
        while text.encode() not in seen and time.monotonic() < deadline:
            ready, _, _ = select.select([master], [], [], 0.1)
            if ready:
                try:
                    seen += os.read(master, 4096)
                except OSError:
                    break
        assert text.encode() in seen, seen.decode(errors="replace")[-2000:]

    try:
        expect("profeta>")
        os.write(master, b"run\r")
        expect("running in the background")
        time.sleep(0.3)
        os.write(master, b"\x03")  # Ctrl-C
        expect("paused at cycle")
        os.write(master, b"quit\r")
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
    assert proc.returncode == 0


def test_ctrl_c_stops_a_loop_inside_one_cycle(tmp_path):
    spin = tmp_path / "spin.pfa"
    spin.write_text('goal go/0\ngoal spin/1\ngo() >> [ show_line("looping"), spin(0) ]\n'
                    'spin("N") >> [ "M = N + 1", spin("M") ]\nachieve go()\n')
    proc = _start(["run", "--cycle-time-limit", "0", str(spin)], _env(tmp_path))
    _wait_for_line(proc, "looping")  # running (a fixed sleep could end while it still imported, on a loaded host)
    time.sleep(0.3)  # in the loop
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert time.monotonic() - sent < 3.0
    assert "Traceback" not in err


# Modules of profeta_lang's run-time layers where a signal may raise KeyboardInterrupt (R21):
# the places that wait on the user's behalf or start a program, and the user-facing front
# ends. Every other module of these layers is the engine's bookkeeping and must be in
# faults._BOOKKEEPING (larktables.py loads a front end's parser before anything runs). (The tools above them, the .pfa compiler, the language server and
# the ROS 2 bridge are interruptible as a whole: they are not listed.)
_LAYERS = ("", "core", "engine", "python", "agents", "launch", "replay", "views", "cli", "repl")
_INTERRUPTIBLE = {"_moved.py", "larktables.py", "_deferred.py", "core/clock.py", "core/entities.py", "engine/builtins.py", "python/dsl.py",
                  "views/graph.py", "launch/build.py", "launch/signals.py", "launch/attitudes.py", "launch/lines.py", "cli/main.py", "cli/__main__.py",
                  "cli/commands.py", "cli/output.py", "cli/load.py", "cli/check.py", "cli/run.py", "cli/run_common.py",
                  "cli/run_system.py", "cli/run_replay.py", "cli/graph.py", "cli/compile.py", "cli/interactive.py",
                  "cli/fmt.py",
                  "repl/session.py", "repl/attitudes.py", "repl/clock.py", "repl/line.py", "repl/running.py",
                  "repl/show.py", "repl/terminal.py", "repl/base.py", "repl/asl.py", "repl/asl_show.py",
                  "cli/run_asl.py", "cli/run_asl_tools.py", "cli/graph_asl.py",
                  "views/asl_graph.py", "views/asl_trace.py", "replay/asl.py", "replay/asl_gateway.py",
                  "cli/run_mixed.py", "cli/run_inspect.py", "cli/inspect.py", "cli/run_fleet.py", "cli/router.py",
                  # read on the main thread before any run (fleet file, certificates); the router's own
                  # handler only notes a signal, it never raises inside a session call
                  "agents/fleet.py", "agents/certs.py", "agents/router.py",
                  # the lock-step fleet's waits (R34): a signal ends the run, the leader's System says so
                  "agents/lockstep.py", "cli/run_lockstep.py",
                  # now() reads a clock for user code; a system's stdout writes for it (a write blocked on a
                  # full pipe must stay interruptible; its lock is released by `with` on the way out)
                  "engine/running.py", "agents/output.py"}
# The Jason agent (engine/asl) runs in the thread of `profeta run`, which Ctrl-C stops as a whole:
# no state of it outlives the interrupt, so all of it may be interrupted.
_INTERRUPTIBLE |= {p.relative_to(Path(__file__).resolve().parents[1] / "profeta_lang").as_posix()
                   for p in (Path(__file__).resolve().parents[1] / "profeta_lang" / "engine" / "asl").glob("**/*.py")
                   if p.name != "__init__.py"}


def test_every_engine_module_is_safe_from_a_signal():
    # A module added to the engine and forgotten here lets Ctrl-C land inside its state
    # changes (it happened: lazyevent.py's shared lock, held by an interrupted `with`).
    from profeta_lang.core import faults

    package = Path(faults.__file__).parents[1]
    modules = {p.relative_to(package).as_posix() for layer in _LAYERS
               for p in (package / layer).glob("*.py" if layer == "" else "**/*.py")
               if p.name != "__init__.py"}
    bookkeeping = {Path(p).relative_to(package).as_posix() for p in faults._BOOKKEEPING if p.endswith(".py")}
    assert modules - _INTERRUPTIBLE == bookkeeping, (
        "classify the new module: add it to faults._BOOKKEEPING, or to _INTERRUPTIBLE here")


def test_a_signal_handler_never_waits_for_an_events_lock():
    # The handler runs on the thread it interrupted, which may hold the Event's lock right
    # then (re-taking it inside wait()): a plain set() there waited for itself forever.
    import threading

    from profeta_lang.engine.lazyevent import LazyEvent, set_from_handler

    plain = threading.Event()
    lazy = LazyEvent()
    lazy.wait(0)  # now backed by a real Event
    for event, lock in ((plain, plain._cond._lock), (lazy, lazy._event._cond._lock)):
        with lock:  # as if this thread were inside wait()
            assert set_from_handler(event) is False  # returned at once: nothing set, nothing waited for
        assert not event.is_set()
        assert set_from_handler(event) is True and event.is_set()
    fresh = LazyEvent()  # no real Event yet: the flag alone
    assert set_from_handler(fresh) is True and fresh.is_set()


def test_a_stop_that_could_not_wake_the_idle_wait_is_seen_within_a_slice():
    import threading

    from profeta_lang import Engine
    from profeta_lang.engine.loop import _WAIT_SLICE

    engine = Engine()
    done = threading.Event()

    def run():
        engine.run(stop_when_idle=False, wall_timeout=30)
        done.set()

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    time.sleep(0.2)  # idle, waiting for input with no timeout
    engine._stopping = True  # what interrupt() does when the wake-up's lock was taken
    assert done.wait(_WAIT_SLICE * 10), "the idle wait never looked at the stop flag"


def test_an_output_that_closes_ends_the_run_quietly_and_finishes_the_recording(tmp_path):
    # `profeta run forklift.pfa | head -3`: once head has gone, every line the world printed failed,
    # the scanner's action with it, and the robot limped on for half an hour with nobody reading.
    recording = tmp_path / "run.jsonl"
    forklift = Path(__file__).parents[1] / "programs" / "forklift.pfa"
    proc = _start(["run", "--record", str(recording), str(forklift)], _env(tmp_path))
    assert proc.stdout.readline()  # the first line of the run's log: then the reader goes away
    proc.stdout.close()
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 141, err  # 128 + SIGPIPE, as a Unix tool ends in a closed pipe
    assert err == ""  # no error from each print that found the pipe gone
    assert json.loads(recording.read_text().splitlines()[-1])["outcome"] == "interrupted"
