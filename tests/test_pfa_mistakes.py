"""Known mistakes -> diagnostics: the table in tests/data/pfa/mistakes.txt, one case per test."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from profeta_lang.core.errors import Severity
from profeta_lang.pfa import compile_text

TABLE = Path(__file__).parent / "data" / "pfa" / "mistakes.txt"
sys.path.insert(0, str(TABLE.parent / "examples"))  # the tutorial's robot module
_EXPECT = re.compile(r"(\d+):(\d+): (error|warning): (.*?)(?: \| hint: (.*))?$")


def _cases():
    text = TABLE.read_text(encoding="utf-8")
    for block in re.split(r"^=== ", text, flags=re.M)[1:]:
        name, rest = block.split("\n", 1)
        source, expect = rest.split("--- expect\n", 1)
        wanted = []
        for line in expect.splitlines():
            line = line.strip()
            if not line:
                continue
            m = _EXPECT.match(line)
            assert m, f"bad expectation in {name!r}: {line!r}"
            wanted.append((int(m.group(1)), int(m.group(2)), Severity(m.group(3)), m.group(4), m.group(5)))
        yield pytest.param(source, wanted, id=name.strip())


@pytest.mark.parametrize("source, wanted", list(_cases()))
def test_known_mistake(source, wanted, tmp_path):
    path = tmp_path / "case.pfa"
    path.write_text(source, encoding="utf-8")
    found = compile_text(source, str(path)).diagnostics
    got = [(d.span.line, d.span.column, d.severity, d.message, d.hint or "") for d in found]

    def matches(w, g):
        return w[:3] == g[:3] and w[3] in g[3] and (w[4] is None or w[4] in g[4])

    for w in wanted:
        assert any(matches(w, g) for g in got), f"expected {w}, got {got}"
    errors = [g for g in got if g[2] is Severity.ERROR]
    wanted_errors = [w for w in wanted if w[2] is Severity.ERROR]
    assert len(errors) == len(wanted_errors), f"errors: {errors}"
    for d in found:
        assert d.span is not None and d.span.line >= 1 and d.span.column >= 1
        assert "__ANON" not in d.message and "Token(" not in d.message
        assert not set(d.message) & set("\x01\x02\x03\x04"), "a masked guard or condition leaked into a message"


class _CountingPattern:
    """Stands for a compiled pattern, counting the lines it is asked to match."""

    def __init__(self, pattern):
        self.pattern, self.calls = pattern, 0

    def match(self, *args):
        self.calls += 1
        return self.pattern.match(*args)


def test_checking_n_broken_lines_does_work_linear_in_n(monkeypatch):
    """Issue 30: a file of N unclosed strings was re-scanned whole once per broken line (N^2 lines read)."""
    from profeta_lang.pfa.syntax import parser

    work = {}
    for n in (1000, 2000, 4000):
        counter = _CountingPattern(parser._BLOCK_HEAD)
        monkeypatch.setattr(parser, "_BLOCK_HEAD", counter)
        text = "".join(f'x("unclosed {i}\n' for i in range(n)) + "def g():\n    x(\"open\n"
        diagnostics = compile_text(text, "broken.pfa").diagnostics
        assert [d.span.line for d in diagnostics[:3]] == [1, 2, 3]
        assert all(d.message == "this string is never closed" for d in diagnostics)
        work[n] = counter.calls
    # Lines looked at: a few passes over the file, not one pass per broken line.
    assert work[4000] <= 2.5 * work[2000] <= 2.5 * 2.5 * work[1000], work
    assert work[4000] <= 100 * 4000, work


class _CountingText(str):
    """A text that tallies how many characters ``count`` was asked to read in it."""

    read = 0

    def count(self, sub, start=0, end=None):
        self.read += (len(self) if end is None else end) - start
        return super().count(sub, start, end)


def test_scanning_n_unclosed_brackets_reads_the_text_a_bounded_number_of_times():
    """Each unclosed bracket's line was found by counting the newlines before it: N^2 characters read."""
    from profeta_lang.pfa.syntax.scanner import scan

    text = _CountingText("".join(f"x(( {i}\n" for i in range(4000)))
    found = scan(text)
    assert [p.line for p in found.problems[:3]] == [1, 2, 3] and len(found.problems) == 3999
    assert [(p.kind, p.column) for p in found.problems[:1]] == [("bracket", 2)]
    assert text.read <= 2 * len(text)
