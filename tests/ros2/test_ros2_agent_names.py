"""The ROS 2 showcase (programs/ros2/forklift_agent.py) reports under programs/forklift.pfa, not a temporary copy."""

from __future__ import annotations

import rosutil  # noqa: F401 - first: skips without ROS 2, keeps discovery local

import importlib.util
from pathlib import Path

import pytest

from profeta_lang.cli import EXIT_FINDINGS, EXIT_LOAD, EXIT_OK

ROOT = Path(__file__).resolve().parents[2]
AGENT = ROOT / "programs" / "ros2" / "forklift_agent.py"


@pytest.fixture
def agent(monkeypatch):
    spec = importlib.util.spec_from_file_location("forklift_agent", AGENT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.chdir(ROOT)
    return module


def test_the_showcase_checks_programs_forklift_pfa_itself(agent, capsys):
    assert agent.main(["check", "--werror"]) == EXIT_OK
    assert capsys.readouterr() == ("", "")


def test_a_mistake_in_the_swapped_text_is_reported_at_the_line_of_programs_forklift_pfa(agent, monkeypatch, capsys):
    lines = agent.PROGRAM.read_text().splitlines()
    line = next(i for i, text in enumerate(lines, 1) if "stop_robot()" in text)
    swapped = agent.ros_program
    monkeypatch.setattr(agent, "ros_program", lambda text: swapped(text).replace("stop_robot()", "stop_robt()", 1))
    assert agent.main(["check"]) == EXIT_FINDINGS
    out = capsys.readouterr().out
    column = lines[line - 1].index("stop_robot") + 1
    assert out.startswith(f"programs/forklift.pfa:{line}:{column}: error: unknown name `stop_robt`")
    assert "stop_robt()" in out.split("\n")[1]  # the caret is under the text that was compiled
    assert "/tmp" not in out
    # `run` (the showcase's default) says the same, and names the same file on refusing to run.
    assert agent.main(["--max-cycles", "1"]) == EXIT_LOAD
    err = capsys.readouterr().err
    assert f"programs/forklift.pfa:{line}:{column}: error" in err
    assert "profeta: programs/forklift.pfa not run: " in err
