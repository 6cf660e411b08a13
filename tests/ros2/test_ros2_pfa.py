"""ROS 2 bindings declared in `.pfa` (`ros2 topic|publish|service|action|node`): checked without running code, run for real."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
import time

import pytest
import rosutil  # first: skips without ROS 2, keeps discovery local
from geometry_msgs.msg import Pose2D, Twist
from rosutil import (  # noqa: F401 - fixtures
    Diagnostics,
    Running,
    doubling_service,
    fibonacci_server,
    peer,
    topic_prefix,
    wait_until,
)
from std_msgs.msg import Empty

from profeta_lang.core.errors import Severity
from profeta_lang.launch import build_engine
from profeta_lang.pfa.compile.compiler import compile_file, compile_text
from profeta_lang.pfa.syntax.fmt import format_text
from profeta_lang.ros2 import RosBridge
from profeta_lang.ros2.bindings import GoalBinding

ROBOT = """\
ros2 node "{node}"
ros2 topic "{p}/pose" geometry_msgs/msg/Pose2D -> singleton pose(x, y, theta) qos reliable
ros2 topic "{p}/bump" std_msgs/msg/Empty -> reactor bump()
ros2 publish "{p}/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)
ros2 service "{p}/double" test_msgs/srv/BasicTypes <- double(int32_value) -> reply doubled(int32_value) timeout 5
ros2 action "{p}/fib" test_msgs/action/Fibonacci <- fib(order) -> result fib_done(sequence)

+bump() / pose("X", "_", "T") >> [ drive("X", "T"), double(21), fib(4) ]
+doubled(21, "D") >> [ "seen.append(('doubled', D))" ]
+fib_feedback(4, "S") >> [ "seen.append(('feedback', S))" ]
+fib_done(4, "Status", "S") >> [ "seen.append(('result', Status, S))" ]
"""


def _errors(compiled):
    return [(d.span.line, d.span.column, d.message, d.hint) for d in compiled.diagnostics
            if d.severity is Severity.ERROR]


def test_pfa_declarations_bind_topics_publishers_services_and_actions_to_real_nodes(peer, topic_prefix, tmp_path):
    path = tmp_path / "robot.pfa"
    path.write_text(ROBOT.format(node="pfa_robot", p=topic_prefix))
    compiled = compile_file(str(path))
    assert compiled.ok, compiled.diagnostics
    # The entities are known to the compiler with their arities (plans are checked against them).
    arity = {name: compiled.entities[name].arity for name in ("pose", "bump", "drive", "double", "doubled", "fib",
                                                            "fib_accepted", "fib_feedback", "fib_done")}
    assert arity == {"pose": 3, "bump": 0, "drive": 2, "double": 1, "doubled": 2, "fib": 1, "fib_accepted": 1,
                     "fib_feedback": 2, "fib_done": 3}
    program = compiled.program
    assert [s.name for s in program.setup] == ["pfa_robot_node"]  # the node opens with the program
    seen: list = []
    for plan in program.plans:
        plan.namespace["seen"] = seen
    diags = Diagnostics()
    engine = build_engine(program, reporter=diags)
    commands: list = []
    peer.create_subscription(Twist, topic_prefix + "/cmd_vel", commands.append, 10)
    doubling_service(peer, topic_prefix + "/double")
    server_log: list = []
    server = fibonacci_server(peer, topic_prefix + "/fib", server_log, step=0.01)
    pose_pub = peer.create_publisher(Pose2D, topic_prefix + "/pose", 10)
    bump_pub = peer.create_publisher(Empty, topic_prefix + "/bump", 10)
    run = Running(engine)
    try:
        assert wait_until(lambda: pose_pub.get_subscription_count() and bump_pub.get_subscription_count()
                          and peer.count_publishers(topic_prefix + "/cmd_vel"))
        pose_pub.publish(Pose2D(x=1.5, y=2.0, theta=0.25))
        assert wait_until(lambda: any(b.name == "pose" for b in engine.kb))
        bump_pub.publish(Empty())
        assert wait_until(lambda: commands and any(e[0] == "result" for e in seen)), (commands, seen, diags.messages())
    finally:
        run.finish()
        server.destroy()
    assert (commands[0].linear.x, commands[0].angular.z) == (1.5, 0.25)
    assert ("doubled", 42) in seen
    assert ("result", "succeeded", (0, 1, 1, 2, 3)) in seen
    assert [e for e in seen if e[0] == "feedback"]  # the default `<action>_feedback`, every field
    assert diags.messages() == []


def test_a_node_with_many_action_clients_opens_them_all_attached_before_its_executor_spins(topic_prefix, tmp_path, monkeypatch):
    # rclpy's ActionClient joins the node's waitables before it makes its own lock: one made while the
    # executor spins can be asked for its entities half built ("'ActionClient' object has no attribute
    # '_lock'", dozens of times, under load). The bridge makes every binding before the executor thread.
    lines = ['ros2 node "many_actions"']
    lines += [f'ros2 action "{topic_prefix}/fib{i}" test_msgs/action/Fibonacci <- fib{i}(order)' for i in range(30)]
    path = tmp_path / "many.pfa"
    path.write_text("\n".join(lines) + "\nreactor go/0\n+go() >> [ fib0(3) ]\n")
    compiled = compile_file(str(path))
    assert compiled.ok, compiled.diagnostics
    diags = Diagnostics()
    engine = build_engine(compiled.program, reporter=diags)
    spinning_at_open: list = []
    attached_at_open: list = []
    real_open = GoalBinding.open

    def open_and_look(self, node, engine):
        spinning_at_open.append(any(t.name == "ros2-many_actions" for t in threading.enumerate()))
        try:  # (a peer may see the node in the graph from the first binding on: the bridge is attached by then)
            attached_at_open.append(RosBridge.of(engine) is self.bridge)
        except LookupError:
            attached_at_open.append(False)
        real_open(self, node, engine)

    monkeypatch.setattr(GoalBinding, "open", open_and_look)
    run = Running(engine)
    try:
        assert wait_until(lambda: len(spinning_at_open) == 30)
        time.sleep(0.5)  # the executor has spun over every client
    finally:
        run.finish()
    assert spinning_at_open == [False] * 30
    assert attached_at_open == [True] * 30
    assert diags.messages() == []


def test_profeta_check_finds_ros_mistakes_at_their_token_without_running_code(tmp_path):
    (tmp_path / "robot.py").write_text("raise SystemExit('robot.py must not run under profeta check')\n")
    text = textwrap.dedent("""\
        import robot
        ros2 topic "/pose" geometry_msgs/msg/Pose2d -> singleton pose(x, y, theta)
        ros2 topic "/odom" geometry_msgs/msg/Pose2D -> singleton odom(x, yaw) qos sensor
        ros2 publish "/cmd" geometry_msgs/msg/Twist <- drive(linear.x, angular) depth 0
        ros2 service "/lift" test_msgs/srv/BasicTypes <- lift(int32_value) -> result lifted qos latched
        ros2 action "/fib" test_msgs/action/Fibonacci <- fib(order) -> result fib_done(sequense)
        ros2 topic "/odd" std_msgs/srv/Empty -> reactor odd()
        +odom("X", "Y") >> [ drive("X") ]
        """)
    path = tmp_path / "bad.pfa"
    path.write_text(text)
    compiled = compile_file(str(path), run_imports=False)
    errors = _errors(compiled)
    by_line = {}
    for line, col, message, hint in errors:
        by_line.setdefault(line, []).append((col, message, hint))
    assert by_line[2] == [(20, by_line[2][0][1], "did you mean `geometry_msgs/msg/Pose2D`?")]
    assert "no msg type 'Pose2d'" in by_line[2][0][1]
    (c1, m1, h1), (c2, m2, h2) = by_line[3]
    assert (c1, m1) == (66, "geometry_msgs/msg/Pose2D has no field 'yaw' (fields: x, y, theta)")
    assert h1 is None  # the message lists the fields already
    assert (c2, m2, h2) == (71, "unknown QoS preset 'sensor'; the presets are sensor_data, reliable, latched",
                            "did you mean `sensor_data`?")
    assert any("'angular' is a whole geometry_msgs/msg/Vector3 message" in m and "angular.x" in m
               for _, m, _ in by_line[4])
    assert any("QoS depth is a whole number" in m for _, m, _ in by_line[4])
    assert [m for _, m, _ in by_line[5]] == ["a `ros2 service` line answers with `reply`, not `result`",
                                            "`qos` does not go on a `ros2 service` line"]
    assert by_line[6][0][1:] == ("test_msgs/action/Fibonacci result: test_msgs/action/Fibonacci_Result has no field "
                                 "'sequense' (fields: sequence)",
                                 "did you mean `sequence`?")
    assert "is a service type; this declaration needs a message type" in by_line[7][0][1]
    # Plans are checked against the entities the lines declare; robot.py was read, never run.
    assert [m for _, m, _ in by_line[8]] == ["`drive` takes 2 arguments, but 1 is given here"]


def test_a_wrong_arity_against_a_topic_binding_is_a_check_error_and_the_lines_format_stably():
    text = textwrap.dedent("""\
        ros2 topic "/pose" geometry_msgs/msg/Pose2D -> singleton pose qos sensor_data
        ros2 publish "/cmd" geometry_msgs/msg/Twist <- drive
        +pose("X", "Y") >> [ drive("X", 0, 0, 0, 0, 0) ]
        """)
    compiled = compile_text(text, "arity.pfa", run_imports=False)
    assert [(line, m) for line, _, m, _ in _errors(compiled)] == [
        (3, "`pose` takes 3 arguments, but 2 are given here")]  # `pose` alone: every leaf field (x, y, theta)
    assert compiled.entities["drive"].arity == 6
    inside = compile_text('def g(x):\n    ros2 topic "/a" std_msgs/msg/Int32 -> reactor a(data)\ng(1)\n', "def.pfa",
                          run_imports=False)
    assert any("cannot be inside a `def` or `if`" in m for _, _, m, _ in _errors(inside))
    messy = 'ros2  topic "/p"  geometry_msgs/msg/Pose2D->singleton pose( x,y ) qos  sensor_data depth 4\n'
    tidy, problems = format_text(messy)
    assert problems == [] and tidy == 'ros2 topic "/p" geometry_msgs/msg/Pose2D -> singleton pose(x, y) qos sensor_data depth 4\n'
    assert format_text(tidy)[0] == tidy


def test_convert_hands_the_message_to_a_python_function_and_options_are_checked(tmp_path):
    (tmp_path / "conv.py").write_text("def seen(msg):\n    return (msg.x, msg.y)\n")
    text = textwrap.dedent("""\
        from conv import seen
        ros2 topic "/pallet" geometry_msgs/msg/Point -> singleton pallet/2 convert seen
        ros2 topic "/other" geometry_msgs/msg/Point -> singleton other(x) convert seen
        ros2 topic "/third" geometry_msgs/msg/Point -> singleton third/2
        ros2 topic "/fourth" geometry_msgs/msg/Point -> singleton fourth/1 convert unseen
        ros2 node "a b"
        """)
    path = tmp_path / "conv.pfa"
    path.write_text(text)
    for run_imports in (False, True):
        compiled = compile_file(str(path), run_imports=run_imports)
        messages = [(line, m) for line, _, m, _ in _errors(compiled)]
        assert [line for line, _ in messages] == [3, 4, 5, 6], messages
        assert "with `convert`, the function makes the arguments" in messages[0][1]
        assert "`third/2` goes with `convert`" in messages[1][1]
        assert "`convert unseen`: `unseen` is not defined in this file" in messages[2][1]
        assert "a ROS 2 node name is letters" in messages[3][1]
        assert compiled.entities["pallet"].arity == 2


def _env():
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return env


_WITHOUT_ROS = "import sys; sys.modules['rclpy'] = None; from profeta_lang.cli import main; sys.exit(main(sys.argv[1:]))"


def test_without_ros_installed_check_warns_and_run_says_how_to_install(tmp_path):
    (tmp_path / "robot.pfa").write_text(ROBOT.format(node="no_ros", p="/none"))
    check = subprocess.run([sys.executable, "-c", _WITHOUT_ROS, "check", "robot.pfa"], cwd=tmp_path, env=_env(),
                           capture_output=True, text=True, timeout=60)
    out = check.stdout + check.stderr
    assert check.returncode == 0, out
    assert "robot.pfa:2:1: warning: ROS 2 is not installed here: the ROS types, fields and QoS" in out
    assert 'pip install ".[ros2]"' in out and "Traceback" not in out
    run = subprocess.run([sys.executable, "-c", _WITHOUT_ROS, "run", "robot.pfa"], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=60)
    out = run.stdout + run.stderr
    assert run.returncode != 0
    assert "robot.pfa:2:1: error: this program declares ROS 2 bindings, but ROS 2 is not installed" in out
    assert 'pip install ".[ros2]"' in out and "Traceback" not in out


def test_a_misspelt_endpoint_is_found_by_check_and_the_set_up_names_the_node(tmp_path):
    text = 'ros2 topic "a b" std_msgs/msg/Int32 -> reactor a(data)\nros2 service "/x" test_msgs/srv/Empty <- x()\n'
    compiled = compile_text(text, str(tmp_path / "odd-name.pfa"), run_imports=False)
    assert [(line, col, m) for line, col, m, _ in _errors(compiled)] == [
        (1, 12, "'a b' is not a ROS topic name (like '/robot/pose')")]
    fixed = compile_text(text.replace('"a b"', '"/a_b"'), str(tmp_path / "odd-name.pfa"), run_imports=False)
    assert [s.name for s in fixed.program.setup] == ["odd_name_node"]  # the file's name, as a node name


def test_a_lockstep_bridge_holds_readings_for_a_sensor_in_declaration_order(peer, topic_prefix):
    from std_msgs.msg import Int32

    from profeta_lang import Engine
    from profeta_lang.ros2 import RosBridge

    ros = RosBridge("agent_lockstep", lockstep=True)
    ros.topic(topic_prefix + "/a", "std_msgs/msg/Int32", "a", kind="reactor", fields="data")
    ros.topic(topic_prefix + "/b", "std_msgs/msg/Int32", "b", kind="belief", fields="data")
    diags = Diagnostics()
    engine = Engine(reporter=diags)
    engine.add_sensor(ros.node())
    run = Running(engine)
    pub_a = peer.create_publisher(Int32, topic_prefix + "/a", 10)
    pub_b = peer.create_publisher(Int32, topic_prefix + "/b", 10)
    try:
        assert wait_until(lambda: pub_a.get_subscription_count() and pub_b.get_subscription_count())
        assert RosBridge.of(engine) is ros
        for pub, value in ((pub_b, 1), (pub_a, 2), (pub_b, 3)):
            pub.publish(Int32(data=value))
        assert ros.wait_held(3, 10.0)
        taken = ros.take()
        assert not [b for b in engine.kb if b.name in ("a", "b")]  # held: nothing went to the engine itself
    finally:
        run.finish()
    assert [(r.name, r.args) for r in taken] == [("a", (2,)), ("b", (1,)), ("b", (3,))]  # declared order, then arrival
    assert ros.take() == [] and diags.messages() == []
    with pytest.raises(LookupError):
        RosBridge.of(engine)  # the node closed with the engine


def test_option_use_sim_time_and_the_node_line_reach_the_bridge(tmp_path):
    path = tmp_path / "sim.pfa"
    path.write_text('option use_sim_time = True\nros2 node "simmed" namespace "/robot1"\n'
                    'ros2 topic "/odom" std_msgs/msg/Int32 -> reactor odom(data)\n+odom("N") >> [ show_line("N") ]\n')
    compiled = compile_file(str(path))
    assert compiled.ok, compiled.diagnostics
    bridge = compiled.program.setup[0].factory._bridge
    assert (bridge.node_name, bridge.namespace, bridge.use_sim_time, bridge.lockstep) == ("simmed", "/robot1", True, False)
    assert bridge.span.line == 2


def test_profeta_check_checks_the_literal_declarations_of_a_python_bindings_module_without_running_it(tmp_path):
    bindings = tmp_path / "py_bindings.py"
    bindings.write_text(textwrap.dedent("""\
        from profeta_lang import SingletonBelief
        from profeta_lang.ros2 import RosBridge, RosAction

        class pose(SingletonBelief): pass
        class drive(RosAction): pass

        ros = RosBridge("py_bindings")
        ros.topic("/pose", "geometry_msgs/msg/Pose2D", pose, fields=("x", "yaw"), qos="sensor")
        ros.publisher("/cmd", "geometry_msgs/msg/Twst", drive, fields=("linear.x", "angular.z"))
        ros.service("/lift", "test_msgs/srv/BasicTypes", "lift", fields="int32_valu", timeout=0)
        ros.topic("/p2", "geometry_msgs/msg/Pose2D", "p2", fields=FIELDS, depth=0)
        ros.topic("/fine", "std_msgs/msg/Int32", "fine", fields="data", qos={"preset": "latched", "depth": 5})
        py_node = ros.node
        raise SystemExit("profeta check must not run this module")
        """))
    (tmp_path / "py.pfa").write_text('from py_bindings import *\n+pose("X", "Y") >> [ drive("X", "Y") ]\n'
                                     "sensor py_node()\n")
    compiled = compile_file(str(tmp_path / "py.pfa"), run_imports=False)
    found = [(d.span.file, d.span.line, d.span.column, d.message, d.hint) for d in compiled.diagnostics
             if d.severity is Severity.ERROR]
    assert {f[0] for f in found} == {str(bindings)}  # at the declarations, in the .py file (`py_node` is known)
    assert [(line, col) for _, line, col, _, _ in found] == [(8, 67), (8, 79), (9, 23), (10, 65), (10, 87), (11, 73)]
    messages = [m for *_, m, _ in found]
    assert "has no field 'yaw'" in messages[0] and "unknown QoS preset 'sensor'" in messages[1]
    assert found[2][4] == "did you mean `geometry_msgs/msg/Twist`?" and found[3][4] == "did you mean `int32_value`?"
    assert "timeout is a number of seconds above 0" in messages[4] and "QoS depth is a whole number" in messages[5]
    # The classes written out get their arities from the literal fields, so plans are checked against them.
    assert (compiled.entities["pose"].arity, compiled.entities["drive"].arity) == (2, 2)


def test_the_language_server_sees_what_a_ros2_line_declares(tmp_path):
    from profeta_lang.lsp.navigate import hover

    path = tmp_path / "lsp.pfa"
    path.write_text('ros2 topic "/pose" geometry_msgs/msg/Pose2D -> singleton pose\n'
                    'ros2 publish "/cmd" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)\n'
                    '+pose("X", "_", "_") >> [ drive("X", 0) ]\n')
    compiled = compile_file(str(path), run_imports=False)
    line = path.read_text().splitlines()[2]
    on_pose = hover(compiled, str(path), 3, line.index("pose") + 1, line)
    on_drive = hover(compiled, str(path), 3, line.index("drive") + 1, line)
    assert "singleton pose/3" in on_pose and "topic /pose (geometry_msgs/msg/Pose2D), every field" in on_pose
    assert "action drive(linear_x, angular_z)" in on_drive and "fields linear.x, angular.z" in on_drive
    assert [(r.span.line, r.span.column) for r in compiled.index.definitions(("entity", "drive", None))] == [(2, 48)]
