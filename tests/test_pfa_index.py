"""The reference index: definitions and uses of names, and the unused-name warnings built on it."""

from __future__ import annotations

from profeta_lang.pfa import compile_file

PROGRAM = '''belief a/1, spare/0
const SPEED = 3
const UNUSED = 4
def g(x):
    +a(x) / (lambda: x > SPEED) >> [ show("é", x) ]
def never(y):
    pass
g(1)
stage("s")
+start() >> [ set_stage("s") ]
'''


def _compile(tmp_path, text=PROGRAM, name="p.pfa", extra=None):
    for other, body in (extra or {}).items():
        (tmp_path / other).write_text(body, encoding="utf-8")
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return compile_file(str(path)), str(path)


def _where(refs):
    return [(r.span.line, r.span.column, r.definition) for r in refs]


def test_definitions_and_uses_have_spans(tmp_path):
    result, path = _compile(tmp_path)
    index = result.index
    assert _where(index.occurrences(("entity", "a", None))) == [(1, 8, True), (5, 6, False)]
    assert _where(index.occurrences(("const", "SPEED", path))) == [(2, 7, True), (5, 26, False)]
    assert _where(index.occurrences(("group", "g", None))) == [(4, 5, True), (8, 1, False)]
    # The stage's name inside the quotes, both where it is opened and entered.
    assert _where(index.occurrences(("stage", "s", None))) == [(9, 8, True), (10, 26, False)]
    ref = index.at(path, 10, 3)
    assert (ref.kind, ref.name) == ("entity", "start")


def test_a_group_parameter_is_not_a_use_of_a_constant_of_that_name(tmp_path):
    text = 'belief b/1\nconst x = 1\ndef g(x):\n    +b(x) >> [ show(x) ]\ng(2)\n'
    result, path = _compile(tmp_path, text)
    assert result.index.uses(("const", "x", path)) == []
    assert any(d.code == "unused-name" and "`x`" in d.message for d in result.diagnostics)


def test_unused_declarations_groups_and_constants_warn_once_each(tmp_path):
    result, _ = _compile(tmp_path)
    unused = sorted(d.message for d in result.diagnostics if d.code == "unused-name")
    assert unused == [
        "belief `spare` is declared but never used",
        "constant `UNUSED` is defined but never used",
        "plan group `never` is defined but never used",
    ]
    assert result.ok


def test_an_included_library_is_not_blamed_for_what_the_program_leaves_unused(tmp_path):
    lib = "belief lib_only/0\ndef lib_group():\n    pass\n"
    result, _ = _compile(tmp_path, 'include "lib.pfa"\n+start() >> [ show("hi") ]\n', extra={"lib.pfa": lib})
    assert not [d for d in result.diagnostics if d.code == "unused-name"]
    includes = [r for r in result.index.refs if r.kind == "include"]
    assert [(r.name, r.scope) for r in includes] == [("lib.pfa", str((tmp_path / "lib.pfa").resolve()))]


def test_a_name_a_message_sends_is_a_use_of_its_declaration(tmp_path):
    # The check asks a sent name to be declared (R23), so the declaration must not then be "never used".
    text = ('reactor ping/1\nreactor pong/1\nreactor news/0\nreactor spare/0\naccept signal ping / 1\n'
            '+ping("X") / source("S") >> [ send("S", "signal", "pong", "X"), broadcast("signal", "news") ]\n')
    result, path = _compile(tmp_path, text)
    assert _where(result.index.uses(("entity", "pong", None))) == [(6, 52, False)]
    assert _where(result.index.uses(("entity", "news", None))) == [(6, 86, False)]
    unused = [d.message for d in result.diagnostics if d.code == "unused-name"]
    assert unused == ["reactor `spare` is declared but never used"]
