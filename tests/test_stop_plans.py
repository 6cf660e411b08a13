"""The stop plans (R37 in docs/semantics.md): ``+stopping(Why)`` plans run when the agent stops, before it closes.

In the Python DSL and in ``.pfa``; ``profeta check``, ``fmt`` and the language
server accept them; ``profeta run`` passes the signal's reason and keeps the
stop time limit. Over ROS 2 (a zero velocity left as the robot's last
command on SIGINT and SIGTERM): tests/ros2/test_ros2_stop.py.
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

from conftest import Diagnostics

from profeta_lang import (
    Action,
    Belief,
    Engine,
    Goal,
    Reactor,
    RunResult,
    Sensor,
    VirtualClock,
    defining,
    every,
    halt,
    stopping,
)
from profeta_lang.cli import main
from profeta_lang.pfa import compile_text

ROOT = Path(__file__).resolve().parents[1]
LOG: list = []


class log(Action):
    def execute(self):
        LOG.append(tuple(self.args))


class Port(Sensor):
    """A device the stop plans still use: its stop() hook must come after them."""

    polls = 0

    def sense(self):
        Port.polls += 1
        return None

    def stop(self):
        LOG.append(("port closed",))


class stopper(Action):
    def execute(self):
        self.engine.stop()


class work(Goal):
    pass


class park(Goal):
    pass


class moving(Belief):
    pass


class tick(Reactor):
    pass


def setup_function():
    LOG.clear()
    Port.polls = 0


def _engine(diags=None) -> Engine:
    return Engine(VirtualClock(), reporter=diags if diags is not None else Diagnostics())


def test_r37_stop_plans_run_on_halt_before_the_stop_hooks_and_say_why():
    eng = _engine()
    eng.add_sensor(Port())
    with defining(eng):
        work() >> [+moving(1), log("working"), halt(3)]
        +stopping("Why") / moving("S") >> [log("stopping", "Why", "S"), park("Why")]
        park("Why") >> [-moving(1), log("parked", "Why")]
    eng.achieve(work())
    assert eng.run(max_cycles=20) is RunResult.HALTED
    assert LOG == [("working",), ("stopping", "halt", 1), ("parked", "halt"), ("port closed",)]
    assert eng.exit_status == 3  # halt(3)'s status stands
    assert not eng.kb.contains("moving", (1,))  # the stop plan's subgoal ran to its end
    eng.shutdown()  # idempotent: the stop plans ran once
    assert LOG.count(("port closed",)) == 1 and len(LOG) == 4


def test_r37_the_reason_follows_how_the_run_ended():
    for run, expected in ((lambda e: e.run(max_cycles=3), "limit"), (lambda e: e.run(stop_when_idle=True), "idle"),
                          (lambda e: None, "end")):
        LOG.clear()
        eng = _engine()
        with defining(eng):
            +stopping("Why") >> [log("Why")]
        eng.start()
        run(eng)
        eng.shutdown()
        assert LOG == [(expected,)]
    eng = _engine()
    with defining(eng):
        +stopping("Why") >> [log("Why")]
    eng.run(max_cycles=1)
    LOG.clear()
    eng.shutdown("terminate")  # what profeta run passes for SIGTERM
    assert LOG == [("terminate",)]


def test_r37_stop_plans_take_only_their_own_events_and_leave_the_queue_as_it_was():
    eng = _engine()
    eng.add_sensor(Port())
    with defining(eng):
        work() >> [every(0.01, "tick"), +moving(5), stopper(), log("after the stop")]  # stop() mid-body (R21)
        +tick() >> [log("tick")]
        +stopping("_") >> [+moving(0), log("stop plan")]
        +moving("X") >> [log("moving", "X")]  # an event a stop plan raises is taken in the stop cycles
    eng.achieve(work())
    assert eng.run(max_cycles=50) is RunResult.STOPPED
    polls, queued = Port.polls, [str(e) for e in eng.events()]
    assert queued == ["+moving(5)"]
    eng.assert_belief(tick())  # external input while stopping: not applied by the stop plans
    LOG.clear()
    eng.shutdown()
    assert LOG == [("stop plan",), ("moving", 0), ("port closed",)]
    assert Port.polls == polls  # no sensor polled meanwhile
    assert [str(e) for e in eng.events()] == queued  # as stop() left it (R21)


def test_r37_a_stop_plan_past_the_limit_is_cut_short_and_reported():
    diags = Diagnostics()
    eng = Engine(VirtualClock(), reporter=diags)
    eng.stop_time_limit = 0.2
    with defining(eng):
        +stopping("_") >> [log("stopping"), park(1)]
        park("N") >> ["M = N + 1", park("M")]  # loops for ever
    eng.start()
    eng.shutdown()
    assert LOG == [("stopping",)]
    assert [d.message for d in diags] == [
        "the stop plans ran past the stop time limit (0.2 s); the rest of them is dropped"]


def test_r37_check_fmt_and_the_language_server_accept_stop_plans(tmp_path, capsys):
    text = ('option stop_time_limit = 1.5\ngoal main/0\nmain() >> [ show_line("hi") ]\nachieve main()\n'
            '+stopping("Why") / (lambda: Why != "halt") >> [ show_line("stopped:", "Why") ]\n')
    path = tmp_path / "s.pfa"
    path.write_text(text, encoding="utf-8")
    assert compile_text(text, "s.pfa").diagnostics == []
    assert main(["check", str(path)]) == 0
    assert main(["fmt", "--check", str(path)]) == 0
    # Stop plans alone are a library to include (programs/ros2/forklift_stop.pfa), not a program with no input.
    assert compile_text('+stopping("Why") >> [ show_line("Why") ]\n', "only.pfa").diagnostics == []
    capsys.readouterr()
    wrong = 'option stop_time_limit = "soon"\n+stopping() >> [ show_line("x") ]\n'
    errors = [d.message for d in compile_text(wrong, "w.pfa").diagnostics if d.severity.value == "error"]
    assert sorted(errors) == ["`option stop_time_limit` is a number of seconds (0 or None: no limit), not 'soon'",
                              "`stopping` takes 1 argument, but 0 are given here"]
    from profeta_lang.lsp.session import Session

    session = Session()
    session.open(str(tmp_path / "w.pfa"), wrong)
    found = [d.message for d in session.check(str(tmp_path / "w.pfa")).diagnostics if d.severity.value == "error"]
    assert sorted(found) == sorted(errors)


BLOCKING = """\
option virtual_time = False
option stop_time_limit = 0.5
goal main/0
main() >> [ show_line("working") ]
+stopping("Why") >> [ show_line("stopping:", "Why"), wait_seconds(30), show_line("never") ]
achieve main()
"""


def test_r37_profeta_run_says_why_and_cuts_a_blocking_stop_plan_at_the_limit(tmp_path):
    (tmp_path / "b.pfa").write_text(BLOCKING, encoding="utf-8")
    for sig, status, why in ((signal.SIGINT, 130, "interrupt"), (signal.SIGTERM, 143, "terminate")):
        proc = subprocess.Popen([sys.executable, "-m", "profeta_lang.cli", "run", "b.pfa", "--timeout", "60"],
                                cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
        try:
            assert proc.stdout.readline().strip() == "working"
            proc.send_signal(sig)
            out, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        assert proc.returncode == status, err
        assert out.splitlines() == [f"stopping: {why}"]  # "never": the wait was interrupted at the limit
        assert "the stop plans ran past the stop time limit (0.5 s)" in err and "Traceback" not in err


def test_r37_each_agent_of_a_system_runs_its_stop_plans(tmp_path, capsys):
    for name, body in (("a", 'show_line("a works"), halt()'), ("b", 'show_line("b works")')):
        (tmp_path / f"{name}.pfa").write_text(f'goal main/0\nmain() >> [ {body} ]\n'
                                              f'+stopping("W") >> [ show_line("{name} stops:", "W") ]\n'
                                              'achieve main()\n', encoding="utf-8")
    assert main(["run", "-q", "--virtual-time", str(tmp_path / "a.pfa"), str(tmp_path / "b.pfa")]) == 0
    lines = capsys.readouterr().out.splitlines()
    # a halts (its stop plan runs at once, in the round), b stops when the run ends.
    assert lines == ["[a] a works", "[a] a stops: halt", "[b] b works", "[b] b stops: end"]
