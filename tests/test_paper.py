"""The paper's own examples, run as a user runs them (``python script.py``), output compared exactly.

Each ``tests/paper/NAME.py`` is a program written against the paper's API
(``from profeta_lang import *``) and ``NAME.out`` its exact expected stdout.
Regenerate an ``.out`` with ``python tests/paper/NAME.py > tests/paper/NAME.out``
after checking the new output by hand.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

PAPER = Path(__file__).parent / "paper"
CASES = sorted(p.stem for p in PAPER.glob("*.out"))


def run_script(name: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(PAPER / f"{name}.py")],
        cwd=PAPER,
        capture_output=True,
        text=True,
        timeout=60,
    )


@pytest.mark.parametrize("name", CASES)
def test_paper_example_output(name):
    result = run_script(name)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert result.stdout == (PAPER / f"{name}.out").read_text()


def test_program3_belief_stages_match_stage_abstraction():
    # Section 7: the same plans with and without stages behave the same.
    assert (PAPER / "program3.out").read_text() == (PAPER / "program3_stages.out").read_text()


def test_cases_found():
    assert {"factorial", "fig2", "fig3", "program3", "program4", "drive_and_avoid"} <= set(CASES)
