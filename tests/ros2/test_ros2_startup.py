"""Starting beside a robot: the first cycle's publish, goal and service call all reach it (docs/ros2.md)."""

from __future__ import annotations

import os

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import Diagnostics, Running, reap, topic_prefix, wait_until  # noqa: F401 - fixtures
from test_ros2_liveness import robot

from profeta_lang.core import ir
from profeta_lang.core.entities import BeliefKind
from profeta_lang.launch import build_engine
from profeta_lang.pfa.compile.compiler import compile_file

PROGRAM = """\
ros2 node "startup_{pid}"
ros2 publish "{p}/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)
ros2 action "{p}/fib" test_msgs/action/Fibonacci <- fib(order) -> result fib_done(sequence)
ros2 service "{p}/double" test_msgs/srv/BasicTypes <- double(int32_value) -> reply doubled(int32_value) timeout 5

reactor go/0

+go() >> [ drive(0.3, 0), fib(3), double(21) ]
+fib_done(3, "Status", "S") >> [ "seen.append(('result', Status, S))" ]
+doubled(21, "D") >> [ "seen.append(('doubled', D))" ]
+action_failed("Name", "Args", "Error") >> [ "seen.append(('failed', Name, Error))" ]
"""


def test_the_first_cycles_publish_goal_and_call_reach_a_robot_already_up(tmp_path, topic_prefix):
    path = tmp_path / "startup.pfa"
    path.write_text(PROGRAM.format(pid=os.getpid(), p=topic_prefix))
    compiled = compile_file(str(path))
    assert compiled.ok, compiled.diagnostics
    proc = robot(topic_prefix)  # up before the program: the program is "started beside its robot"
    seen: list = []
    for plan in compiled.program.plans:
        plan.namespace["seen"] = seen
    diags = Diagnostics()
    engine = build_engine(compiled.program, reporter=diags)
    engine.assert_belief(ir.Atom("go", ()), kind=BeliefKind.REACTOR)  # +go() is the first cycle's event
    run = Running(engine)
    try:
        assert wait_until(lambda: len(seen) >= 2, 10), (seen, diags.messages())
    finally:
        run.finish()
        proc.terminate()
        out, _ = proc.communicate(10)
        reap(proc)
    assert sorted(seen) == [("doubled", 42), ("result", "succeeded", (0, 1, 1, 2))], diags.messages()
    lines = out.splitlines()
    assert "cmd 0.3" in lines and "goal 3" in lines  # the robot saw the first cycle's command and goal
    assert not [m for m in diags.messages() if "did not return within" not in m]  # (a loaded machine's slow start)
