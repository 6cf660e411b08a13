"""A ROS 2 run recorded against a fake robot node replays with the same decisions and no ROS graph (docs/ros2.md)."""

from __future__ import annotations

import rosutil  # first: skips without ROS 2, keeps discovery local
from rosutil import doubling_service, fibonacci_server, peer, topic_prefix  # noqa: F401 - fixtures

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

from rosutil import reap, wait_until

from profeta_lang.cli import main

ROOT = Path(__file__).resolve().parents[2]

PROGRAM = """\
ros2 node "replayed_agent"
ros2 topic "{p}/range" std_msgs/msg/Float32 -> reactor range(data)
ros2 publish "{p}/cmd_vel" geometry_msgs/msg/Twist <- drive(linear.x, angular.z)
ros2 action "{p}/fibonacci" test_msgs/action/Fibonacci <- fib(order) -> result fib_done(sequence)
ros2 service "{p}/double" test_msgs/srv/BasicTypes <- double(int32_value) -> reply doubled(int32_value)
belief stopped/0

+range("R") / (lambda: R < 1.0) & not stopped() >> [ +stopped(), drive(0.0, 0.0), show_line("wall"), fib(4) ]
+range("_") / not stopped() >> [ drive(0.3, 0.0) ]
+fib_done(4, "Status", "Seq") >> [ show_line("fib", "Status", "Seq"), double(21) ]
+doubled(21, "D") >> [ show_line("doubled", "D"), halt() ]
"""

_DECISIONS = ("event", "plan", "no_plan", "step", "output", "stage", "failure", "intentions_dropped", "halt")


def _decisions(path: Path) -> list[dict]:
    records = [json.loads(line) for line in path.read_text().splitlines()]
    return [{k: v for k, v in r.items() if k != "time"} for r in records if r["kind"] in _DECISIONS]


def test_a_recorded_ros2_run_replays_with_the_same_decisions_and_no_ros_graph(tmp_path, peer, topic_prefix,
                                                                              monkeypatch, capsys):
    from geometry_msgs.msg import Twist
    from std_msgs.msg import Float32

    fibonacci_server(peer, f"{topic_prefix}/fibonacci", [], step=0.02)
    doubling_service(peer, f"{topic_prefix}/double")
    commands: list[float] = []
    peer.create_subscription(Twist, f"{topic_prefix}/cmd_vel", lambda m: commands.append(m.linear.x), 100)
    ranges = peer.create_publisher(Float32, f"{topic_prefix}/range", 10)
    (tmp_path / "agent.pfa").write_text(PROGRAM.format(p=topic_prefix))
    env = dict(os.environ, PYTHONPATH=str(ROOT))  # this tree's profeta_lang
    agent = subprocess.Popen([sys.executable, "-m", "profeta_lang.cli", "run", "agent.pfa", "--timeout", "60",
                              "--record", "run.rec", "--trace-json", "rec.jsonl"], cwd=tmp_path, env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    done = threading.Event()

    def drive_to_the_wall():  # the robot nears a wall: 2.0 m, 1.5 m, ... until the program stops it
        assert wait_until(lambda: peer.count_subscribers(f"{topic_prefix}/range") > 0, 30.0)
        distance = 2.0
        while not done.is_set():
            ranges.publish(Float32(data=distance))
            distance = max(0.25, distance - 0.25)
            time.sleep(0.05)

    robot = threading.Thread(target=drive_to_the_wall, daemon=True)
    robot.start()
    try:
        out, err = agent.communicate(timeout=90)
    finally:
        done.set()
        reap(agent)
    assert agent.returncode == 0, err
    assert out.splitlines() == ["wall", "fib succeeded (0, 1, 1, 2, 3)", "doubled 42"]
    assert wait_until(lambda: commands and commands[-1] == 0.0, 5.0) and 0.3 in commands

    # The replay: no node may open, nothing of the graph is there (the robot's topics stop meanwhile).
    from profeta_lang.ros2.node import NodeRuntime

    def no_node(self):
        raise AssertionError("a replay opened a ROS 2 node")

    monkeypatch.setattr(NodeRuntime, "start", no_node)
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    code = main(["run", "agent.pfa", "--replay", "run.rec", "--trace-json", "rep.jsonl"])
    replay_out, replay_err = capsys.readouterr()
    assert code == 0, replay_err
    assert replay_out == out
    assert "diverges" not in replay_err and "error" not in replay_err, replay_err
    recorded, replayed = _decisions(tmp_path / "rec.jsonl"), _decisions(tmp_path / "rep.jsonl")
    assert replayed == recorded
    sent = [(r["op"], r["to"], r["action"]) for r in replayed if r["kind"] == "output"]
    assert sent[-3:] == [("publish", f"{topic_prefix}/cmd_vel", "drive(0.0, 0.0)"),
                         ("goal", f"{topic_prefix}/fibonacci", "fib(4)"), ("call", f"{topic_prefix}/double", "double(21)")]
    assert [a for op, _, a in sent if op == "publish"].count("drive(0.3, 0.0)") == commands.count(0.3)


def test_a_replay_that_would_publish_otherwise_says_where_it_diverges(tmp_path, capsys):
    # A recording whose program was edited since: the replay reports the difference, sending nothing.
    prefix = "/t_diverges"
    (tmp_path / "agent.pfa").write_text(PROGRAM.format(p=prefix).replace("drive(0.3, 0.0)", "drive(0.5, 0.0)"))
    lines = [{"format": "profeta-record/1", "program": "agent.pfa", "clock": "real"},
             {"c": 1, "t": 0.5}, {"c": 1, "input": "add", "name": "range", "args": [2.0], "kind": "reactor"},
             {"c": 1, "out": "publish", "via": "ros2", "to": f"{prefix}/cmd_vel", "name": "drive", "args": [0.3, 0.0]},
             {"end": 1, "t": 0.6, "outcome": "time_limit"}]
    (tmp_path / "run.rec").write_text("".join(json.dumps(line) + "\n" for line in lines))
    code = main(["run", str(tmp_path / "agent.pfa"), "--replay", str(tmp_path / "run.rec")])
    err = capsys.readouterr().err
    assert code == 124, err
    assert ("warning: replay diverges at cycle 1: drive(0.5, 0.0) would publish /t_diverges/cmd_vel; the recording "
            "has publish /t_diverges/cmd_vel drive(0.3, 0.0)") in err
