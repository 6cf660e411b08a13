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
