"""Declarations checked with file:line, a .pfa program over ROS 2, and stopping it with SIGINT and SIGTERM."""

from __future__ import annotations

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import peer, topic_prefix  # noqa: F401 - fixtures

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from profeta_lang.ros2 import RosBridge, Ros2DeclarationError

from rosutil import reap, wait_until

BINDINGS = """\
from profeta_lang.ros2 import RosBridge

ros = RosBridge("echo_agent")
ros.topic("{prefix}/ping", "std_msgs/msg/Int32", "ping", kind="reactor", fields="data")
ros.publisher("{prefix}/pong", "std_msgs/msg/Int32", "pong", fields="data")
ros.export(globals())
"""

PROGRAM = """\
from echo_bindings import *

+ping(0) >> [ show_line("ready"), pong(0) ]
+ping("N") >> [ pong("N") ]
sensor echo_agent_node()
"""

ROBOT = """\
import sys, time
from profeta_lang.ros2.node import NodeRuntime
from std_msgs.msg import Int32

rt = NodeRuntime("echo_robot")
node = rt.start()
pub = node.create_publisher(Int32, "{prefix}/ping", 10)
answers = []
node.create_subscription(Int32, "{prefix}/pong", lambda m: answers.append(m.data), 10)
end = time.monotonic() + 20
n = 0
while time.monotonic() < end and not answers:  # until the program answers the first ping
    pub.publish(Int32(data=0)); time.sleep(0.1)
print("answered", answers[0], flush=True)
while time.monotonic() < end:  # then keep it busy until it is stopped
    n += 1; pub.publish(Int32(data=n)); time.sleep(0.01)
rt.close()
"""


def _write(tmp_path, prefix):
    (tmp_path / "echo_bindings.py").write_text(BINDINGS.format(prefix=prefix))
    (tmp_path / "echo.pfa").write_text(PROGRAM)
    (tmp_path / "robot.py").write_text(ROBOT.format(prefix=prefix))


def _env():
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return env


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_pfa_program_over_ros2_stops_cleanly_on_sigint_and_sigterm(tmp_path, topic_prefix, sig, status):
    _write(tmp_path, topic_prefix)
    robot = subprocess.Popen([sys.executable, "robot.py"], cwd=tmp_path, stdout=subprocess.PIPE, text=True, env=_env())
    agent = subprocess.Popen([sys.executable, "-m", "profeta_lang.cli", "run", "echo.pfa"], cwd=tmp_path,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert agent.stdout.readline().strip() == "ready"
        assert robot.stdout.readline().strip() == "answered 0"
        time.sleep(0.3)  # messages in flight both ways while it stops
        agent.send_signal(sig)
        out, err = agent.communicate(timeout=15)
    finally:
        reap(agent, robot)
    assert agent.returncode == status, err
    assert "Traceback" not in err and "terminate called" not in err and "Aborted" not in err, err


def test_a_bad_declaration_is_reported_at_its_line_and_profeta_check_sees_the_bound_classes(tmp_path):
    (tmp_path / "bad_bindings.py").write_text(textwrap.dedent("""\
        from profeta_lang import SingletonBelief
        from profeta_lang.ros2 import RosBridge, RosAction

        class pose(SingletonBelief): pass
        class drive(RosAction): pass

        ros = RosBridge("bad")
        ros.topic("/pose", "geometry_msgs/msg/Pose2D", pose, fields=("x", "yaw"))
        ros.publisher("/cmd", "geometry_msgs/msg/Twist", drive, fields=("linear.x", "angular.z"))
        bad_node = ros.node
    """))
    (tmp_path / "bad.pfa").write_text('from bad_bindings import *\n+pose("X", "Y") >> [ drive("X", "Y") ]\n')
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", "bad.pfa"], cwd=tmp_path,
                          capture_output=True, text=True, env=_env(), timeout=60)
    assert done.returncode != 0
    out = done.stdout + done.stderr
    assert "bad.pfa:1:" in out and "bad_bindings.py:8:" in out
    assert "has no field 'yaw'" in out and "x, y, theta" in out
    assert "Traceback" not in out
    # profeta check runs no code, yet checks the literal declarations from the module's source, at the argument;
    # it sees the classes the bindings write and bind, so the fixed ROS 2 program checks clean.
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "check", "bad.pfa"], cwd=tmp_path,
                          capture_output=True, text=True, env=_env(), timeout=60)
    assert done.returncode == 1 and "bad_bindings.py:8:67: error:" in done.stdout and "no field 'yaw'" in done.stdout
    fixed = (tmp_path / "bad_bindings.py").read_text().replace('("x", "yaw")', '("x", "y")')
    (tmp_path / "bad_bindings.py").write_text(fixed)
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "check", "bad.pfa"], cwd=tmp_path,
                          capture_output=True, text=True, env=_env(), timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_bridge_binds_classes_written_in_the_bindings():
    from profeta_lang import Reactor, SingletonBelief
    from profeta_lang.ros2 import RosAction

    class pose(SingletonBelief):
        pass

    class lift_to(RosAction):
        pass

    class lifted(Reactor):
        pass

    ros = RosBridge("classes")
    assert ros.topic("/pose", "geometry_msgs/msg/Pose2D", pose) is pose
    assert ros.service("/lift", "test_msgs/srv/BasicTypes", lift_to, fields="int32_value", reply=lifted) is lift_to
    assert lift_to.arity == 1 and lift_to.reply is lifted
    with pytest.raises(Ros2DeclarationError, match="is a singleton class; kind='reactor' says otherwise"):
        ros.topic("/pose2", "geometry_msgs/msg/Pose2D", pose, kind="reactor")
    with pytest.raises(Ros2DeclarationError, match="must be a subclass of RosAction"):
        ros.publisher("/cmd", "std_msgs/msg/Int32", pose)


@pytest.mark.parametrize("declare, message", [
    (lambda r: r.topic("/a", "std_msgs/msg/Nope", "a"), "package 'std_msgs' has no msg type 'Nope'"),
    (lambda r: r.topic("/a", "no_such_msgs/msg/X", "a"), "cannot import ROS package 'no_such_msgs'"),
    (lambda r: r.topic("/a", "std_msgs/srv/String", "a"), "is a service type; this declaration needs a message type"),
    (lambda r: r.topic("/a", "std_msgs/msg/Int32", "a", kind="fact"), "kind is one of singleton, reactor, belief"),
    (lambda r: r.topic("/a", "std_msgs/msg/Int32", "a", qos="fast"), "unknown QoS preset 'fast'"),
    (lambda r: r.topic("/a", "std_msgs/msg/Int32", "a", depth=0), "QoS depth is a whole number"),
    (lambda r: r.topic("a b", "std_msgs/msg/Int32", "a"), "is not a ROS topic name"),
    (lambda r: r.publisher("/v", "geometry_msgs/msg/Twist", "go", fields=("linear",)), "is a whole geometry_msgs/msg/Vector3"),
    (lambda r: r.publisher("/v", "geometry_msgs/msg/Twist", "go", fields=("linear.x.y",)), "'linear.x' is a double"),
    (lambda r: r.service("/s", "test_msgs/srv/BasicTypes", "s", timeout=0), "timeout is a number of seconds"),
    (lambda r: r.action("/f", "test_msgs/action/Fibonacci", "f", fields="length"), "has no field 'length'"),
])
def test_a_bad_declaration_fails_where_it_is_written(declare, message):
    ros = RosBridge("decl")
    with pytest.raises(Ros2DeclarationError) as info:
        declare(ros)
    assert message in info.value.message
    assert info.value.span.file == __file__  # the user's line, not the bridge's


def test_a_name_declared_twice_and_the_default_fields():
    ros = RosBridge("names")
    twist = ros.publisher("/cmd", "geometry_msgs/msg/Twist", "drive")
    assert twist.arity == 6  # every leaf, depth first: linear.x ... angular.z
    fib = ros.action("/fib", "test_msgs/action/Fibonacci", "fib")
    assert fib.arity == 1 and fib.result.__name__ == "fib_result"
    with pytest.raises(Ros2DeclarationError, match="already declared"):
        ros.topic("/fib_result", "std_msgs/msg/Int32", "fib_result")


def test_a_publish_action_with_the_wrong_arguments_fails_its_plan(peer, topic_prefix):
    from profeta_lang import Engine, defining, Reactor

    class go(Reactor):
        pass

    from rosutil import Diagnostics, Running

    ros = RosBridge("agent_args")
    cmd = ros.publisher(topic_prefix + "/cmd", "geometry_msgs/msg/Twist", "cmd", fields=("linear.x", "angular.z"))
    diags = Diagnostics()
    eng = Engine(reporter=diags)
    with defining(eng):
        +go(1) >> [cmd(1.0)]
        +go(2) >> [cmd("fast", 0)]
    eng.add_sensor(ros.node())
    run = Running(eng)
    eng.assert_belief(go(1))
    eng.assert_belief(go(2))
    assert wait_until(lambda: len(diags) >= 2), diags
    run.finish()
    text = "\n".join(diags.messages())
    assert "cmd takes 2 arguments (linear.x, angular.z), 1 given" in text
    assert "field 'linear.x' is a double; 'fast' does not fit" in text
    assert all(d.span is not None and d.span.file == __file__ for d in diags)


@pytest.mark.parametrize("type_name, path, value, expected", [
    ("std_msgs/msg/Float64", "data", 2, 2.0),            # a plan's 2 fits a double
    ("std_msgs/msg/Int8", "data", 3.0, 3),               # a whole float fits an int
    ("std_msgs/msg/Bool", "data", 1, True),
    ("std_msgs/msg/Int32MultiArray", "data", (1, 2, 3), (1, 2, 3)),
    ("std_msgs/msg/String", "data", "hi", "hi"),
])
def test_a_value_is_converted_into_its_field(type_name, path, value, expected):
    from profeta_lang.ros2 import messages

    cls = messages.resolve_type(type_name, "msg")
    msg = cls()
    messages.write_field(msg, (path,), messages.check_path(cls, path), value)
    assert messages.read_field(msg, (path,)) == expected


@pytest.mark.parametrize("type_name, value, why", [
    ("std_msgs/msg/Int8", 300, "out of range -128..127"),
    ("std_msgs/msg/Int8", 2.5, "a whole number is needed"),
    ("std_msgs/msg/UInt8", -1, "out of range 0..255"),
    ("std_msgs/msg/Bool", "yes", "True or False is needed"),
    ("std_msgs/msg/String", 5, "a string is needed"),
    ("std_msgs/msg/Float32", "x", "a number is needed"),
])
def test_a_value_that_does_not_fit_its_field_says_why(type_name, value, why):
    from profeta_lang.ros2 import messages

    cls = messages.resolve_type(type_name, "msg")
    with pytest.raises(TypeError, match=why):
        messages.write_field(cls(), ("data",), messages.check_path(cls, "data"), value)
