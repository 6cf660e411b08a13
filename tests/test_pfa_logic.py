"""R26 and R27 in `.pfa` files: the same IR and trace as the Python DSL, `profeta check`'s findings, the tools.

The meaning of `not`, `|` and rules is tested in tests/test_rules_logic.py, whose entities these tests share.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from test_rules_logic import (
    _engine,
    _reachable_rules,
    _run,
    _trace,
    at,
    b,
    c,
    charging,
    d,
    edge,
    go,
    main,
    reachable,
    reserved,
)

from profeta_lang import Goal, PlanCollector, defining, halt, show_line
from profeta_lang.core import ir
from profeta_lang.core.errors import Severity
from profeta_lang.engine import rules as engine_rules
from profeta_lang.pfa import compile_text

EXAMPLES = Path(__file__).parent / "data" / "pfa" / "examples"


def _pfa(text: str, name: str = "logic.pfa"):
    result = compile_text(text, str(Path(__file__).parent / name))
    assert result.program is not None, [d.headline() for d in result.diagnostics]
    return result.program


def _diagnostics(text: str, tmp_path: Path) -> list:
    path = tmp_path / "case.pfa"
    path.write_text(text, encoding="utf-8")
    return compile_text(text, str(path)).diagnostics



def test_r26_precedence_not_then_and_then_or_in_both_front_ends():
    program = _pfa('''
belief b/1, c/1, d/1
reactor go/0
+go() / not b(1) & c(2) | d(3) >> []
+go() / not (b(1) & c(2)) | (d(3) | b(4)) >> []
+go() / b(1) & (c(2) | d(3)) & (lambda: True) >> []
''')
    collector = PlanCollector()
    with defining(collector):
        +go() / (~b(1) & c(2) | d(3)) >> []
        +go() / (~(b(1) & c(2)) | (d(3) | b(4))) >> []
        +go() / (b(1) & (c(2) | d(3)) & (lambda: True)) >> []
    assert program.plans == tuple(collector.plans)
    first = program.plans[0].context
    assert len(first) == 1 and type(first[0]) is ir.Or
    assert [len(alt) for alt in first[0].alternatives] == [2, 1]
    assert type(first[0].alternatives[0][0]) is ir.Not  # not binds tighter than &, & than |
    assert len(program.plans[1].context[0].alternatives) == 3  # a | (b | c) is a | b | c
    assert str(program.plans[2]) == '+go() / b(1) & (c(2) | d(3)) & (lambda: True) >> []'


def test_r26_check_finds_not_of_an_unbound_variable_and_one_only_some_alternatives_bind(tmp_path):
    diags = _diagnostics('''belief b/1, c/1, d/2
reactor go/0
+go() / b("X") & not c("Y") >> [ show_line("X") ]
+go() / b("X") & not (d("X", "Y") & c("Y")) >> [ show_line("X") ]
+go() / b("_") & not c("_") >> []
+go() / (b("X") | c("_")) >> [ show_line("X") ]
+go() / (b("X") | c("X")) & (lambda: X > 1) >> [ show_line("X") ]
''', tmp_path)
    errors = [(d.span.line, d.span.column, d.message) for d in diags if d.severity is Severity.ERROR]
    assert errors == [
        (3, 24, 'variable "Y" is unbound in this `not`: nothing before it binds it, and `not` binds nothing'),
        (6, 42, 'variable "X" is used here, but nothing before it binds it'),
    ]
    hint = next(d.hint for d in diags if d.span.line == 6)
    assert "only some alternatives of the `|` at" in hint and "case.pfa:6:" in hint


def test_r26_pfa_and_dsl_give_the_same_ir_and_trace(capsys):
    text = '''
belief b/1, reserved/1, at/1
reactor charging/0
goal main/0
main() / b("X") & not reserved("X") & (at("X") | charging()) >> [ show_line("take", "X"), halt() ]
main() >> [ show_line("nothing"), halt() ]
believe b("p1")
believe b("p2")
believe reserved("p1")
believe at("p2")
achieve main()
'''
    program = _pfa(text)

    def build():
        main() / (b("X") & ~reserved("X") & (at("X") | charging())) >> [show_line("take", "X"), halt()]
        main() >> [show_line("nothing"), halt()]

    collector = PlanCollector()
    with defining(collector):
        build()
    assert program.plans == tuple(collector.plans)

    one = _engine()
    t1 = _trace(one)
    one.load(program)
    _run(one)
    out1 = capsys.readouterr().out
    two = _engine()
    t2 = _trace(two)
    for plan in collector.plans:
        two.add_plan(plan)
    for belief in (b("p1"), b("p2"), reserved("p1"), at("p2")):
        two.assert_belief(belief)
    two.achieve(main())
    _run(two)
    out2 = capsys.readouterr().out
    assert out1 == out2 == "take p2\n"
    assert t1 == t2


def test_r27_a_pfa_rule_that_recurses_without_end_is_reported_with_its_line(tmp_path, monkeypatch):
    monkeypatch.setattr(engine_rules, "MAX_RULE_DEPTH", 300)
    path = tmp_path / "loop.pfa"
    path.write_text('reactor go/0\nbelief b/1\nrule r("A") :- b("A") | r("A")\n+go() / r("X") >> []\nbelieve go()\n')
    result = compile_text(path.read_text(), str(path))
    diags: list = []
    eng = _engine(diags)
    eng.load(result.program)
    _run(eng)
    [report] = diags
    assert str(report.span) == f"{path}:3:1" and "rule `r/1` went 300 calls deep" in report.message


def test_r27_check_knows_rule_names_arities_and_a_rule_nothing_uses(tmp_path):
    diags = _diagnostics('''belief edge/2
reactor go/0
rule reachable("A", "B") :- edge("A", "B")
rule reachable("A", "B") :- edge("A", "C") & reachable("C", "B")
rule unused("A") :- edge("A", "_") & unused("A")
+go() / reachable("a", "X") & reachabel("X", "_") >> [ show_line("X") ]
+go() / reachable("a") >> []
+go() / reachable("a", "_") >> []
believe go()
''', tmp_path)
    found = [(d.span.line, d.span.column, d.severity.value, d.message, d.hint) for d in diags]
    assert (6, 31, "error", "unknown name `reachabel`: not a declared belief or goal, nor an imported action",
            "did you mean `reachable`?") in found
    assert (7, 9, "error", "`reachable` takes 2 arguments, but 1 is given here",
            f"see its declaration at {tmp_path / 'case.pfa'}:3:6") in found
    assert (5, 6, "warning", "rule `unused` is defined but never used", "remove it, or use it") in found
    assert not any(f[3].startswith("rule `reachable`") for f in found)


def test_r27_check_warns_of_a_rule_with_no_base_case(tmp_path):
    diags = _diagnostics('''belief edge/2, stop/1
reactor go/0
rule loop("A") :- edge("A", "B") & loop("B")
rule a("X") :- b("X")
rule b("X") :- edge("X", "_") & a("X") | a("X")
rule fine("A") :- edge("A", "B") & fine("B")
rule fine("A") :- stop("A")
rule safe("A") :- edge("A", "_") & not loop("A")
rule stop("A") :- stop("A")
+go() / loop("q") & a("q") & fine("q") & safe("q") >> []
believe go()
''', tmp_path)
    found = [(d.span.line, d.message.split(":")[0]) for d in diags if d.code == "no-base-case"]
    assert found == [(3, "rule `loop/1` can never hold"), (4, "rule `a/1` can never hold"),
                     (5, "rule `b/1` can never hold")]
    assert all(d.severity is Severity.WARNING for d in diags if d.code == "no-base-case")


def test_r27_pfa_and_dsl_give_the_same_ir_and_trace(capsys):
    program = _pfa((EXAMPLES / "routes.pfa").read_text(encoding="utf-8"), "routes.pfa")

    class deliver(Goal):
        pass

    def build():
        _reachable_rules()
        main() >> [deliver("c3"), deliver("b2"), deliver("zz"), halt()]
        deliver("To") / (at("Here") & reachable("Here", "To") & ~reserved("To")) >> [
            show_line("route from", "Here", "to", "To")]
        deliver("To") / (reserved("To") | charging()) >> [show_line("To", "is not free now")]
        deliver("To") >> [show_line("no route to", "To")]

    collector = PlanCollector()
    with defining(collector):
        build()
    assert program.plans == tuple(collector.plans)
    assert program.rules == tuple(collector.rules)

    one = _engine()
    t1 = _trace(one)
    one.load(program)
    _run(one)
    out1 = capsys.readouterr().out
    two = _engine()
    t2 = _trace(two)
    two.load(collector.program())
    for belief in (at("dock"), edge("dock", "a1"), edge("a1", "b2"), edge("b2", "c3"), reserved("b2")):
        two.assert_belief(belief)
    two.achieve(main())
    _run(two)
    out2 = capsys.readouterr().out
    assert out1 == out2 == "route from dock to c3\nb2 is not free now\nno route to zz\n"
    assert t1 == t2


def test_r27_a_declared_belief_with_rules_is_queried_beliefs_first(capsys):
    program = _pfa('''
belief linked/2, edge/2
reactor go/0
rule linked("A", "B") :- edge("B", "A")
+go() / linked("x", "Y") & (lambda: Y != "kb") >> [ show_line("Y") ]
+go() >> [ show_line("none") ]
believe linked("x", "kb")
believe edge("back", "x")
believe go()
''')
    assert type(program.plans[0].context[0]) is ir.RuleQuery
    eng = _engine()
    eng.load(program)
    _run(eng)
    assert capsys.readouterr().out == "back\n"


def test_the_language_server_hovers_and_finds_a_rules_definitions_and_references(tmp_path):
    pytest.importorskip("lsprotocol")
    from profeta_lang.lsp.convert import Lines
    from profeta_lang.lsp.navigate import definition, hover, references
    from profeta_lang.lsp.positions import Codec

    text = (EXAMPLES / "routes.pfa").read_text(encoding="utf-8")
    path = tmp_path / "routes.pfa"
    path.write_text(text, encoding="utf-8")
    result = compile_text(text, str(path))
    lines = text.split("\n")
    use_line = next(n for n, line in enumerate(lines, 1) if line.startswith("deliver") and "reachable" in line)
    column = lines[use_line - 1].index("reachable") + 2
    shown = hover(result, str(path), use_line, column, lines[use_line - 1])
    assert "rule reachable/2" in shown and "2 rules" in shown
    assert '`rule reachable("A", "B") :- edge("A", "B")` (line 6)' in shown
    lines_of = lambda file: Lines(path.read_text(encoding="utf-8"), Codec())  # noqa: E731
    found = definition(result, str(path), use_line, column, lines_of)
    assert [loc.range.start.line for loc in found] == [5, 6]  # both rule lines (0-based)
    every = references(result, str(path), use_line, column, lines_of)
    assert sorted(loc.range.start.line for loc in every) == [5, 6, 6, use_line - 1]  # the recursive use too


def test_profeta_run_and_check_a_program_with_rules(capsys):
    from profeta_lang.cli.main import main

    assert main(["run", str(EXAMPLES / "routes.pfa")]) == 0
    assert capsys.readouterr().out == "route from dock to c3\nb2 is not free now\nno route to zz\n"
    assert main(["check", str(EXAMPLES / "routes.pfa")]) == 0
    assert main(["fmt", "--check", str(EXAMPLES / "routes.pfa")]) == 0
