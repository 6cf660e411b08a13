"""A type that exists but is not the topic's: an error at the `.pfa` type, at run time and with `check --ros-graph`."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import Diagnostics, Running, reap, topic_prefix, wait_until  # noqa: F401 - fixtures
from test_ros2_liveness import robot

from profeta_lang.core.errors import Severity
from profeta_lang.launch import build_engine
from profeta_lang.pfa.compile.compiler import compile_file

ROOT = Path(__file__).resolve().parents[2]

PROGRAM = """\
ros2 node "types_{pid}"
ros2 topic "{p}/battery" std_msgs/msg/Int32 -> singleton battery(data)
ros2 action "{p}/fib" test_msgs/action/Fibonacci <- fib(order)

+battery("B") >> [ show_line("battery", "B"), fib(3) ]
"""


def _write(tmp_path, prefix: str) -> Path:
    path = tmp_path / "types.pfa"
    path.write_text(PROGRAM.format(pid=os.getpid(), p=prefix))
    return path


def _type_column(prefix: str) -> int:
    """Where the topic line's type starts (1-based)."""
    return PROGRAM.format(pid=0, p=prefix).splitlines()[1].index("std_msgs") + 1


def test_a_topic_whose_publisher_has_another_type_is_an_error_at_the_declared_type(tmp_path, topic_prefix):
    compiled = compile_file(str(_write(tmp_path, topic_prefix)))
    assert compiled.ok, compiled.diagnostics
    proc = robot(topic_prefix)  # publishes std_msgs/msg/Float32
    diags = Diagnostics()
    engine = build_engine(compiled.program, reporter=diags)
    run = Running(engine)
    try:
        assert wait_until(lambda: mismatches(diags), 10), diags.messages()
    finally:
        run.finish()
        reap(proc)
    [error] = mismatches(diags)  # said once, not at every look
    assert error.message == (f"topic {topic_prefix}/battery: declared as std_msgs/msg/Int32, but its publisher on "
                             f"the ROS graph has std_msgs/msg/Float32; the two exchange nothing")
    assert (Path(error.span.file).name, error.span.line, error.span.column) == ("types.pfa", 2, _type_column(topic_prefix))
    assert error.hint == "declare it as std_msgs/msg/Float32"
    assert not any(b.name == "battery" for b in engine.kb)  # what the issue saw: no reading, ever


def mismatches(diags) -> list:
    return [d for d in diags if d.severity is Severity.ERROR and "declared as" in d.message]


def _check(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", "check", *args], cwd=cwd, capture_output=True,
                          text=True, env=env, timeout=60)


def test_check_ros_graph_reports_the_mismatch_without_running_plans(tmp_path, topic_prefix):
    _write(tmp_path, topic_prefix)
    proc = robot(topic_prefix)
    try:
        plain = _check("types.pfa", cwd=tmp_path)
        graph = _check("--ros-graph", "--ros-graph-wait", "20", "types.pfa", cwd=tmp_path)  # ends once all are seen
    finally:
        reap(proc)
    assert plain.returncode == 0, plain.stdout + plain.stderr  # opt-in: the plain check knows no graph
    assert graph.returncode == 1, graph.stdout + graph.stderr
    out = graph.stdout.splitlines()
    assert out[0] == (f"types.pfa:2:{_type_column(topic_prefix)}: error: topic {topic_prefix}/battery: declared as std_msgs/msg/Int32, "
                      f"but its publisher on the ROS graph has std_msgs/msg/Float32; the two exchange nothing")
    assert out[2].strip() == "^" * len("std_msgs/msg/Int32")  # the caret under the type
    assert "battery" not in graph.stdout.split("1 error")[-1]  # no plan ran: nothing printed by show_line
    assert out[-1] == "1 error, 0 warnings"  # the action's type agrees with its server's


def test_check_ros_graph_says_what_it_did_not_see_and_refuses_a_bad_wait(tmp_path, topic_prefix):
    _write(tmp_path, topic_prefix)
    alone = _check("--ros-graph", "--ros-graph-wait", "0.3", "types.pfa", cwd=tmp_path)  # no robot up
    assert alone.returncode == 0, alone.stdout + alone.stderr
    assert f"warning: topic {topic_prefix}/battery is not on the ROS graph (waited 0.3 s)" in alone.stdout
    bad = _check("--ros-graph", "--ros-graph-wait", "0", "types.pfa", cwd=tmp_path)
    assert bad.returncode == 2 and bad.stderr.strip() == "profeta: --ros-graph-wait is a number of seconds above 0, not 0"
