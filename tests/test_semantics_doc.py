"""docs/semantics.md and the tests stay in step: every rule has tests, every test named there exists."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "semantics.md"


def _test_names() -> set[str]:
    names: set[str] = set()
    for path in [*(ROOT / "tests").glob("test_*.py"), *(ROOT / "tests" / "ros2").glob("test_*.py")]:  # R36: ROS 2
        names.update(re.findall(r"^def (test_\w+)", path.read_text(encoding="utf-8"), re.M))
    return names


def test_every_rule_in_the_docs_has_tests_named_after_it():
    text = DOC.read_text(encoding="utf-8")
    rules = re.findall(r"^\*\*(R\d\d) ", text, re.M)
    # In order, each number once (a number may be left out while its rule is still being written).
    numbers = [int(rule[1:]) for rule in rules]
    assert numbers == sorted(set(numbers)) and numbers[:23] == list(range(1, 24)), "rules are numbered in order"
    existing = _test_names()
    for rule in rules:
        prefix = f"test_{rule.lower()}_"
        assert any(name.startswith(prefix) for name in existing), f"no test named after {rule}"
        section = text.split(f"**{rule} ", 1)[1].split("\n**R", 1)[0]
        cited = re.findall(r"`(test_\w+)`", section)
        assert cited, f"{rule} names no test"
        for name in cited:
            assert name in existing, f"{rule} cites {name}, which does not exist"
