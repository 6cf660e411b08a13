"""`# profeta: ignore[code]` comments keep an accepted warning out of the report (pfa/silence.py)."""

from __future__ import annotations

import sys
from pathlib import Path

from profeta_lang.core.errors import Severity
from profeta_lang.pfa import compile_text

EXAMPLES = Path(__file__).parent / "data" / "pfa" / "examples"
sys.path.insert(0, str(EXAMPLES))  # robot.py
BASE = "import robot\ngoal g/0\ng() >> [ wait_seconds(2) ]{comment}\nachieve g()\nsensor ButtonSensor()\n"


def _codes(comment: str) -> list[str]:
    found = compile_text(BASE.format(comment=comment), str(EXAMPLES / "t.pfa")).diagnostics
    return [d.code for d in found]


def test_a_warning_is_reported_without_a_comment():
    assert "blocking-wait" in _codes("")


def test_ignore_with_the_code_silences_that_warning_only():
    assert "blocking-wait" not in _codes("  # profeta: ignore[blocking-wait] the paper waits here")
    assert "blocking-wait" in _codes("  # profeta: ignore[no-input]")
    assert "blocking-wait" not in _codes("  #profeta:ignore[no-input, blocking-wait]")


def test_a_bare_ignore_silences_every_warning_of_its_line_and_no_other_line():
    assert "blocking-wait" not in _codes("  # profeta: ignore")
    text = BASE.format(comment="") + "# profeta: ignore\n"
    assert "blocking-wait" in [d.code for d in compile_text(text, str(EXAMPLES / "t.pfa")).diagnostics]


def test_an_error_is_never_silenced():
    text = "goal g/0\ng() >> [ stop_robto() ]  # profeta: ignore\nachieve g()\n"
    errors = [d for d in compile_text(text, "t.pfa").diagnostics if d.severity is Severity.ERROR]
    assert errors and "stop_robto" in errors[0].message


def test_the_forklift_program_checks_clean():
    root = Path(__file__).parent.parent
    found = compile_text((root / "programs" / "forklift.pfa").read_text(), str(root / "programs" / "forklift.pfa")).diagnostics
    assert found == []
