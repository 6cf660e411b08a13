"""The forklift of Program 1 over ROS 2: the warehouse node and the program in two processes, the in-process log."""

from __future__ import annotations

import rosutil  # noqa: F401 - first: skips without ROS 2, keeps discovery local
from rosutil import reap

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden" / "forklift"


def test_program_1_over_ros2_prints_the_in_process_log_and_summary():
    env = dict(os.environ, PROFETA_SCENARIO="one_pallet")
    env["PYTHONPATH"] = str(ROOT)  # this tree's profeta_lang, whatever the environment installed
    warehouse = subprocess.Popen([sys.executable, str(ROOT / "programs" / "ros2" / "warehouse_node.py")], env=env,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    agent = subprocess.Popen([sys.executable, str(ROOT / "programs" / "ros2" / "forklift_agent.py")], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        agent_out, agent_err = agent.communicate(timeout=300)
        out, err = warehouse.communicate(timeout=60)
    finally:
        reap(agent, warehouse)
    assert agent.returncode == 0, agent_err
    assert warehouse.returncode == 0, err
    # The same log, byte for byte, as `profeta run programs/forklift.pfa` in one process (tests/golden/forklift).
    assert out == (GOLDEN / "one_pallet.out").read_text()
    assert "result: OK" in out
    assert "Traceback" not in agent_err + err and "error" not in agent_err, agent_err
