"""Random and mutated programs through the parser and checker: only diagnostics, never an exception."""

from __future__ import annotations

import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from profeta_lang.core.errors import Diagnostic
from profeta_lang.pfa import compile_text
from profeta_lang.pfa.syntax.fmt import format_text

DATA = Path(__file__).parent / "data" / "pfa"
sys.path.insert(0, str(DATA / "paper"))
SEEDS = [p.read_text(encoding="utf-8") for p in sorted((DATA / "paper").glob("*.pfa"))]
SEEDS += [p.read_text(encoding="utf-8") for p in sorted((DATA / "examples").glob("*.pfa"))]

PIECES = list('()[]"\'+-/&>:,=\\\n #!.*_') + [
    ">>", "(lambda: ", "def ", "if ", "else:", "stage(", "    ", '"X"', "goal ", '"""', "belief b/1\n",
    "include ", "import ", "sensor ", "achieve ", "const ", "option ", "PROFETA.", "set_stage(", "\t",
    "0777", "1_", "(1,)", "(", ",)", '"\\N"', "1e", "(lambda: (", "elif ", "pass", "@", "\r\n", "'" * 3,
]

CHECK = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _clean(text: str) -> None:
    result = compile_text(text, str(DATA / "paper" / "fuzz.pfa"))
    for d in result.diagnostics:
        assert isinstance(d, Diagnostic)
        assert d.message and "Traceback" not in d.message and "__ANON" not in d.message
        assert not set(d.message) & set("\x01\x02\x03\x04")  # placeholders of the scanner's masking
        if d.span is not None:
            assert d.span.line >= 1 and d.span.column >= 1
    formatted, _ = format_text(text)
    if formatted is not None:
        assert format_text(formatted)[0] == formatted
        if result.program is not None:
            again = compile_text(formatted, str(DATA / "paper" / "fuzz.pfa"))
            assert again.program is not None and again.program.plans == result.program.plans


@st.composite
def mutated(draw):
    text = draw(st.sampled_from(SEEDS))
    for _ in range(draw(st.integers(1, 6))):
        pos = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["insert", "delete", "dup"]))
        if op == "insert":
            text = text[:pos] + draw(st.sampled_from(PIECES)) + text[pos:]
        elif op == "delete":
            text = text[:pos] + text[pos + draw(st.integers(1, 8)):]
        else:
            end = min(len(text), pos + draw(st.integers(1, 40)))
            text = text[:pos] + text[pos:end] + text[pos:]
    return text


@CHECK
@given(mutated())
def test_mutated_programs_give_only_diagnostics(text):
    _clean(text)


@CHECK
@given(st.lists(st.sampled_from(PIECES + ["g()", "b(1)", "show_line(1)", "x", "1", "\n"]), max_size=40).map("".join))
def test_random_programs_give_only_diagnostics(text):
    _clean(text)


@CHECK
@given(st.text(max_size=200))
def test_arbitrary_text_gives_only_diagnostics(text):
    _clean(text)
