"""Stopping safely over ROS 2 (R37): a stop plan's zero velocity is the robot's last command after SIGINT and SIGTERM."""

from __future__ import annotations

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import peer, topic_prefix  # noqa: F401 - fixtures

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from rosutil import reap, wait_until

ROOT = Path(__file__).resolve().parents[2]

PROGRAM = """\
ros2 node "stop_agent"
ros2 publish "{prefix}/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)
reactor tick/0
goal main/0

main() >> [ show_line("driving"), every(0.05, "tick") ]
+tick() >> [ drive(0.3, 0.0) ]
+stopping("Why") >> [ drive(0.0, 0.0), show_line("stopped:", "Why") ]
achieve main()
"""


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT)  # this tree's profeta_lang, whatever the environment installed
    return env


@pytest.mark.parametrize("sig, status, why", [(signal.SIGINT, 130, "interrupt"), (signal.SIGTERM, 143, "terminate")])
def test_r37_sigint_and_sigterm_leave_a_zero_velocity_as_the_robots_last_command(tmp_path, peer, topic_prefix, sig,
                                                                                  status, why):
    from geometry_msgs.msg import Twist

    seen: list[float] = []
    peer.create_subscription(Twist, f"{topic_prefix}/cmd_vel", lambda m: seen.append(m.linear.x), 100)
    (tmp_path / "drive.pfa").write_text(PROGRAM.format(prefix=topic_prefix))
    agent = subprocess.Popen([sys.executable, "-m", "profeta_lang.cli", "run", "drive.pfa", "--timeout", "60"],
                             cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert agent.stdout.readline().strip() == "driving"
        assert wait_until(lambda: seen.count(0.3) >= 3, 20.0), "the robot never saw the program drive"
        agent.send_signal(sig)
        out, err = agent.communicate(timeout=15)
    finally:
        reap(agent)
    assert agent.returncode == status, err
    assert out.strip() == f"stopped: {why}"
    assert wait_until(lambda: seen[-1] == 0.0, 5.0), seen[-5:]
    assert seen[-1] == 0.0 and 0.3 in seen  # the robot's last command is the stop plan's, not the last 0.3 m/s
    assert "Traceback" not in err, err


def test_r37_the_forklift_over_ros2_stops_its_robot_on_sigint():
    # The showcase (programs/ros2): Program 1 drives the warehouse node; Ctrl-C while the robot drives
    # makes forklift_ros2.pfa's stop plan the warehouse's last commands, before the program's node goes.
    env = dict(_env(), PROFETA_SCENARIO="one_pallet")
    warehouse = subprocess.Popen([sys.executable, str(ROOT / "programs" / "ros2" / "warehouse_node.py")], env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    agent = subprocess.Popen([sys.executable, str(ROOT / "programs" / "ros2" / "forklift_agent.py"), "--verbose"],
                             env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        routed = False
        for line in agent.stderr:  # the trace: the first route was sent (a cycle after its step), the robot drives
            routed = routed or line.strip().startswith("step  dijkstra_move_to")
            if routed and line.startswith("cycle "):
                break
        agent.send_signal(signal.SIGINT)
        _, agent_err = agent.communicate(timeout=60)
        out, err = warehouse.communicate(timeout=60)
    finally:
        reap(agent, warehouse)
    assert agent.returncode == 130, agent_err[-2000:]
    log = [line.split("] ", 1)[1] for line in out.splitlines()]
    assert log[0] == "stage area-scan" and log[1].startswith('dijkstra_move_to("start")'), out
    assert log[-3].startswith("stop_robot(): stopped at") and log[-2:] == ["lift_stop(): lift at 0.0 cm",
                                                                            "stop_scanner()"], out
    assert "the program's node is gone" in err


def test_r37_a_node_lingers_past_its_last_message_before_it_closes(peer, topic_prefix):
    # A writer destroyed right after its last publish can take that message with it (closing.py): the stop
    # plan's zero was seen lost once. The node closes no sooner than LINGER after the last message it sent.
    import time

    from std_msgs.msg import Int32

    from profeta_lang import Engine, Reactor, defining
    from profeta_lang.ros2 import RosBridge
    from profeta_lang.ros2.closing import LINGER
    from rosutil import Diagnostics, Running

    seen: list[int] = []
    peer.create_subscription(Int32, f"{topic_prefix}/said", lambda m: seen.append(m.data), 10)
    ros = RosBridge("agent_linger")
    say = ros.publisher(f"{topic_prefix}/said", "std_msgs/msg/Int32", "say", fields="data")
    ros.publisher(f"{topic_prefix}/unused", "std_msgs/msg/Int32", "unused", fields="data")
    class speak(Reactor):
        pass

    engine = Engine(reporter=Diagnostics())
    with defining(engine):
        +speak() >> [say(7)]
    engine.add_sensor(ros.node())
    run = Running(engine)
    engine.assert_belief(speak())
    try:
        assert wait_until(lambda: seen == [7], 10.0), seen
    finally:
        run.finish()  # the bridge's node closes here
    assert ros.runtime is None and time.monotonic() >= ros.last_sent + LINGER
    quiet = RosBridge("agent_quiet")  # published nothing: nothing to linger for
    quiet.publisher(f"{topic_prefix}/quiet", "std_msgs/msg/Int32", "hush", fields="data")
    engine = Engine(reporter=Diagnostics())
    engine.add_sensor(quiet.node())
    Running(engine).finish()
    assert quiet.last_sent is None
