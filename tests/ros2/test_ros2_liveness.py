"""R36: a robot node that goes away is seen: its topics are lost (and back), its running goals fail.

The robot is a process of its own (field_robot.py), killed or stopped
under the program, which runs in this process (an engine on a thread).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import Diagnostics, Running, reap, topic_prefix, wait_until  # noqa: F401 - fixtures

from profeta_lang.launch import build_engine
from profeta_lang.pfa.compile.compiler import compile_file

HERE = Path(__file__).resolve().parent

PROGRAM = """\
ros2 node "live_{pid}"
ros2 topic "{p}/battery" std_msgs/msg/Float32 -> singleton battery(data){lost}
ros2 action "{p}/fib" test_msgs/action/Fibonacci <- fib(order) -> result fib_done(sequence) lost_after 1

+battery("B") >> [ "seen.append(('battery', B))", fib(40) ]
+ros2_lost("T") >> [ "seen.append(('lost', T))" ]
-ros2_lost("T") >> [ "seen.append(('back', T))" ]
+fib_accepted(40) >> [ "seen.append(('accepted',))" ]
+fib_done(40, "Status", "_") >> [ "seen.append(('result', Status))" ]
+action_failed("fib", "Args", "Error") >> [ "seen.append(('failed', Error))" ]
"""


def robot(prefix: str, *args: str) -> subprocess.Popen:
    """The robot process, once it says it is up."""
    proc = subprocess.Popen([sys.executable, str(HERE / "field_robot.py"), prefix, *args], stdout=subprocess.PIPE,
                            text=True, env=dict(os.environ))
    if proc.stdout.readline().strip() != "up":
        reap(proc)
        raise AssertionError("the robot process did not start")
    return proc


def program(tmp_path, prefix: str, lost: str = ""):
    """The program's engine, its reporter and the list its plans append to."""
    path = tmp_path / "live.pfa"
    path.write_text(PROGRAM.format(pid=os.getpid(), p=prefix, lost=lost))
    compiled = compile_file(str(path))
    assert compiled.ok, compiled.diagnostics
    seen: list = []
    for plan in compiled.program.plans:
        plan.namespace["seen"] = seen
    diags = Diagnostics()
    return build_engine(compiled.program, reporter=diags), diags, seen


def battery_held(engine) -> bool:
    return any(b.name == "battery" for b in engine.kb)


def lost_held(engine) -> bool:
    return any(b.name == "ros2_lost" for b in engine.kb)


def test_r36_a_robot_killed_mid_goal_loses_its_topic_and_fails_the_goal(tmp_path, topic_prefix):
    engine, diags, seen = program(tmp_path, topic_prefix, " lost_after 0.5")
    proc = robot(topic_prefix)
    run = Running(engine)
    try:
        assert wait_until(lambda: ("battery", 0.5) in seen, 10)
        assert wait_until(lambda: ("accepted",) in seen, 10), (seen, diags.messages())
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        # lost_after 0.5 on the topic and 1 on the action: both well inside this "it happens at all" wait
        assert wait_until(lambda: any(e[0] == "failed" for e in seen) and ("lost", topic_prefix + "/battery") in seen,
                          8), (seen, diags.messages())
        assert wait_until(lambda: not battery_held(engine), 2)  # the last reading is no longer believed
        assert lost_held(engine)
    finally:
        run.finish()
        reap(proc)
    error = next(e[1] for e in seen if e[0] == "failed")
    assert f"action server {topic_prefix}/fib" in error and "did not answer for 1 s" in error
    assert not any(e[0] == "result" for e in seen)  # failed once, no result after it
    assert any("lost its source: no message for 0.5 s" in m for m in diags.messages())


def test_r36_a_robot_that_leaves_the_graph_is_lost_and_back_when_it_returns(tmp_path, topic_prefix):
    engine, diags, seen = program(tmp_path, topic_prefix)  # no lost_after: the graph alone tells
    proc = robot(topic_prefix)
    run = Running(engine)
    again = None
    try:
        assert wait_until(lambda: ("battery", 0.5) in seen, 10)
        proc.send_signal(signal.SIGINT)  # a clean exit: its node leaves the graph at once
        proc.wait(10)
        assert wait_until(lambda: ("lost", topic_prefix + "/battery") in seen, 8), (seen, diags.messages())
        assert wait_until(lambda: not battery_held(engine), 2)
        again = robot(topic_prefix)
        assert wait_until(lambda: ("back", topic_prefix + "/battery") in seen, 8), (seen, diags.messages())
        assert wait_until(lambda: seen.count(("battery", 0.5)) == 2, 5)  # +battery again: a reading once more
        assert not lost_held(engine)
    finally:
        run.finish()
        reap(proc, *([again] if again else []))
    assert any("its last publisher left the ROS graph; battery(...) is retracted" in m for m in diags.messages())


def test_r36_a_robot_heard_but_gone_before_the_watch_saw_it_in_the_graph_is_lost(tmp_path, topic_prefix):
    """Under load the watch's first look can come after a short-lived robot has come and gone."""
    from profeta_lang.ros2 import RosBridge
    from profeta_lang.ros2.liveness import GRAPH_LAG

    engine, diags, seen = program(tmp_path, topic_prefix)
    run = Running(engine)
    proc = None
    try:
        def watcher():
            try:
                return RosBridge.of(engine).watcher
            except LookupError:  # the node opens when the engine's thread starts it
                return None

        assert wait_until(lambda: watcher() is not None, 10)
        watcher = watcher()
        watcher.stop()  # its looks are taken by hand below, at the moments the race would give them
        binding = next(iter(watcher.topics))
        proc = robot(topic_prefix)
        assert wait_until(lambda: ("battery", 0.5) in seen, 10)
        proc.send_signal(signal.SIGINT)
        proc.wait(10)
        assert wait_until(lambda: watcher.node.count_publishers(binding.topic) == 0, 10)
        now = 1000.0
        watcher.look(now)  # the first look: a message heard, no publisher in the graph (never seen there)
        assert not lost_held(engine)  # inside the graph's lag: not lost yet
        watcher.look(now + GRAPH_LAG + 0.01)
        assert wait_until(lambda: ("lost", topic_prefix + "/battery") in seen, 5), (seen, diags.messages())
        assert wait_until(lambda: not battery_held(engine), 2)
    finally:
        run.finish()
        if proc is not None:
            reap(proc)
    assert any("its last publisher left the ROS graph; battery(...) is retracted" in m for m in diags.messages())


def test_the_field_options_are_checked_at_their_tokens_and_ros2_lost_is_known(tmp_path):
    from profeta_lang.core.errors import Severity

    path = tmp_path / "opts.pfa"
    path.write_text(
        'ros2 topic "/battery" std_msgs/msg/Float32 -> singleton battery(data) lost_after 0\n'
        'ros2 publish "/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z) wait_match -1\n'
        'ros2 service "/double" test_msgs/srv/BasicTypes <- double(int32_value) lost_after 2\n'
        'ros2 action "/fib" test_msgs/action/Fibonacci <- fib(order) lost_after 1.5\n'
        'ros2 publish "/cmd" geometry_msgs/msg/Twist <- go(linear.x) wait_match 0\n'
        '\n'
        '+battery("_") >> [ drive(1, 2), double(3), fib(2), go(1) ]\n'
        '+ros2_lost("T") >> [ show_line("T") ]\n')
    compiled = compile_file(str(path), run_imports=False)
    errors = [(d.span.line, d.span.column, d.message) for d in compiled.diagnostics if d.severity is Severity.ERROR]
    assert errors == [
        (1, 71, "lost_after is a number of seconds above 0, not 0"),
        (2, 79, "wait_match is a number of seconds, 0 or more, not -1"),
        (3, 72, "`lost_after` does not go on a `ros2 service` line"),
    ]
    assert compiled.entities["ros2_lost"].arity == 1  # the watcher's belief, declared by the lines


def test_python_declarations_take_the_field_options_and_refuse_bad_ones():
    import pytest

    from profeta_lang.ros2 import Ros2DeclarationError, RosBridge

    ros = RosBridge("opts")
    ros.topic("/battery", "std_msgs/msg/Float32", "battery", lost_after=1.0)
    ros.publisher("/cmd_vel", "geometry_msgs/msg/Twist", "drive", wait_match=0)
    ros.action("/fib", "test_msgs/action/Fibonacci", "fib")
    assert [getattr(b, "lost_after", None) for b in ros.bindings] == [1.0, None, 2.0]  # a goal's default: 2 s
    assert ros.bindings[1].wait_match == 0 and ros.bindings[1].startup_done  # publishes at once
    with pytest.raises(Ros2DeclarationError, match="lost_after is a number of seconds above 0, not -1"):
        ros.topic("/other", "std_msgs/msg/Float32", "other", lost_after=-1)
