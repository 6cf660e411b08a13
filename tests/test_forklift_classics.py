"""The small classics in programs/ (hello, factorial, counting): golden output, .pfa and DSL alike.

Each ``programs/<name>.pfa`` other than the forklift has a DSL twin
``programs/<name>_dsl.py`` and an expected output
``tests/golden/forklift/classics/<name>.out``. Both run as a user would run
them (``profeta run`` and ``python``) and must print exactly that.
Regenerate with ``pytest --profeta-update`` (see tests/golden/forklift/README.md).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROGRAMS = ROOT / "programs"
GOLDEN = ROOT / "tests" / "golden" / "forklift" / "classics"
# The forklift, the cleaner, the patrol and the fleet have tests of their own (test_forklift_golden.py,
# test_cleaner.py, test_patrol.py, test_fleet.py).
CLASSICS = sorted(p.stem for p in PROGRAMS.glob("*.pfa") if p.stem not in ("forklift", "cleaner", "patrol")
                  and not p.stem.startswith("fleet"))


def _run(argv: list[str]) -> bytes:
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode()
    return proc.stdout


@pytest.mark.parametrize("name", CLASSICS)
def test_classic_program_golden_output(profeta, name):
    pfa = _run([sys.executable, "-m", "profeta_lang.cli", "run", "-q", str(PROGRAMS / f"{name}.pfa")])
    dsl = _run([sys.executable, str(PROGRAMS / f"{name}_dsl.py")])
    profeta.golden(GOLDEN / f"{name}.out", pfa.decode("utf-8"))
    assert dsl == pfa


def test_the_classics_are_there():
    assert {"hello", "factorial", "counting"} <= set(CLASSICS)
