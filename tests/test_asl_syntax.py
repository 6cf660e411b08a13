"""The ``.asl`` front end's syntax: Jason 3.3's AgentSpeak read into the Jason agent's program nodes.

Each construct parses to the nodes Jason's parser makes of it (the programs
are this project's own, in tests/data/asl); mistakes are diagnostics at
their line and column, in plain words; ``.mas2j`` projects list their agents.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from profeta_lang.asl import parse_file, parse_mas2j, parse_plan, parse_term, parse_text
from profeta_lang.core.errors import ProfetaSyntaxError, Severity
from profeta_lang.engine.asl import program as P
from profeta_lang.engine.asl.terms import AnnotVar, Arith, Formula, Partial, PlanTerm, Struct, Var, to_text

DATA = Path(__file__).parent / "data" / "asl"


def program(text: str):
    result = parse_text(text, "t.asl")
    assert result.ok, [d.headline() for d in result.diagnostics]
    return result.program


def plan(text: str) -> P.Plan:
    (only,) = program(text).plans
    return only


def body(steps: str) -> tuple:
    return plan(f"+!g <- {steps}.").body


def error(text: str, path: str = "t.asl"):
    result = parse_text(text, path)
    assert result.program is None
    (first,) = [d for d in result.diagnostics if d.severity is Severity.ERROR][:1]
    return first


# ---------------------------------------------------------------- terms


def test_numbers_are_ints_unless_written_with_a_point_or_an_exponent():
    assert parse_term("42") == 42 and type(parse_term("42")) is int
    assert parse_term("1.5") == 1.5
    assert parse_term("1e3") == 1000.0 and type(parse_term("1e3")) is float
    assert parse_term(".5") == 0.5


def test_a_minus_sign_before_a_number_makes_a_negative_number_and_before_a_variable_an_expression():
    assert parse_term("-3") == -3
    t = parse_term("-X")
    assert type(t) is Arith and t.op == "neg" and type(t.args[0]) is Var


def test_strings_unescape_only_newline_and_quote_as_jason_does():
    assert parse_term(r'"a\nb \"q\" \t"') == 'a\nb "q" \\t'


def test_atoms_structures_quoted_atoms_and_strong_negation():
    assert parse_term("tea") == Struct("tea")
    assert parse_term("price(tea, 1.5)") == Struct("price", (Struct("tea"), 1.5))
    assert parse_term("'Quoted Atom'").functor == "'Quoted Atom'"
    t = parse_term("~raining")
    assert t.neg and t.functor == "raining"


def test_annotations_with_and_without_a_tail():
    t = parse_term("b(1)[source(A), x]")
    assert t.annots[1] == Struct("x") and t.annots[0].functor == "source"
    t = parse_term("b[a | T]")
    assert type(t.annots) is Partial and t.annots.items == (Struct("a"),) and type(t.annots.tail) is Var


def test_lists_proper_with_a_variable_tail_and_with_a_list_tail():
    assert parse_term("[]") == ()
    assert parse_term("[1, [a], \"s\"]") == (1, (Struct("a"),), "s")
    t = parse_term("[H | T]")
    assert type(t) is Partial and t.tail.name == "T"
    assert parse_term("[1 | [2, 3]]") == (1, 2, 3)


def test_arithmetic_precedence_left_association_and_right_associative_power():
    assert to_text(parse_term("1 + 2 * 3 - 4")) == "((1 + (2 * 3)) - 4)"
    assert to_text(parse_term("2 ** 3 ** 2")) == "(2 ** (3 ** 2))"
    assert to_text(parse_term("7 div 2 mod 3 / 1")) == "(((7 div 2) mod 3) / 1)"


def test_formulas_and_binds_tighter_than_or_and_not_takes_one_relation():
    f = parse_term("a & not b | X > 1 & Y =.. L")
    assert f.op == "|" and f.args[0].op == "&" and f.args[0].args[1] == Formula("not", (Struct("b"),))
    assert [a.op for a in f.args[1].args] == [">", "=.."]
    assert {parse_term(f"X {op} 1").op for op in ("=", "==", "\\==", "<", "<=", ">", ">=")} == {
        "=", "==", "\\==", "<", "<=", ">", ">="}


def test_jason_functions_become_arithmetic_and_the_same_names_with_other_arities_stay_literals():
    t = parse_term("math.abs(X) + .length(L)")
    assert [type(a) for a in t.args] == [Arith, Arith] and t.args[0].op == "math.abs"
    assert parse_term("math.pi").op == "math.pi"
    assert type(parse_term(".count(b, N)")) is Struct


def test_each_underscore_variable_is_new_and_a_name_is_one_variable_in_its_clause():
    (rule,) = program("p(X, _, _, _Y, _Y) :- q(X).").rules
    x, a, b, y1, y2 = rule.head.args
    assert rule.body.args[0] is x
    assert len({id(v) for v in (a, b, y1, y2)}) == 4
    (r1, r2) = program("p(X) :- q(X). s(X) :- t(X).").rules
    assert r1.head.args[0] is not r2.head.args[0]


def test_a_variable_with_annotations():
    t = parse_term("L[test, source(S)]")
    assert type(t) is AnnotVar and t.var.name == "L" and t.annots[0] == Struct("test")


def test_plan_terms_body_terms_trigger_terms_and_rule_terms_print_as_jason():
    t = parse_term("{ @l[atomic] +!g(X) : X > 1 <- .print(X); !h }")
    assert type(t.value) is P.Plan and t.text == "@l[atomic] +!g(X) : (X > 1) <- .print(X); !h"
    assert parse_term("{ a; !b }").text == "a; !b"
    assert parse_term("{}") == PlanTerm((), "")
    t = parse_term("{ +!g[_|_] }")
    assert type(t.value) is P.Trigger and t.text == "+!g[_|_]"
    t = parse_term("{ +b; c }")  # a belief trigger and steps: a body that adds b
    assert type(t.value[0]) is P.AddBelief and t.text == "+b; c"
    t = parse_term("{ p(X) :- q(X) & r }")
    assert type(t.value) is P.Rule and t.text == "p(X) :- (q(X) & r)"


# ---------------------------------------------------------------- a whole program


def test_the_constructs_program_parses_to_its_beliefs_rules_goals_and_plans():
    result = parse_file(str(DATA / "constructs.asl"))
    assert result.ok and result.diagnostics == []
    prog = result.program
    assert [to_text(b) for b in prog.beliefs] == [
        "count(0)", "~raining", "price(tea,1.5)[source(shop),fresh]", "pair(-3,1000)",
        '"line\nbreak, "quoted", tab\\t"'.join(["text(", ")"]), "'Quoted Atom'", "numbers([1,2|T])"]
    assert [to_text(r.head) for r in prog.rules] == ["double(X,Y)", "cheap(P)"]
    assert [(to_text(g), s.line) for g, s in prog.goals] == [("start", 15)]
    assert [str(p.trigger) for p in prog.plans] == [
        "+!start", "-!start[error(E),error_msg(Msg)]", "+count(N)[source(A)]", "-count(_)",
        "+?where(X)", "-?where(_)", "+!plans", "+!rules"]


def test_a_plans_label_annotations_and_span_and_its_source_text():
    first = program((DATA / "constructs.asl").read_text()).plans[0]
    assert to_text(first.label) == "boot[atomic]" and first.has_annot("atomic")
    assert (first.span.line, first.span.column, first.span.end_line) == (17, 1, 39)
    assert first.source.startswith("@boot[atomic]\n+!start") and first.source.endswith("act(X, Rest).")


def test_a_label_without_a_name_is_left_for_the_agent_to_name():
    p = plan("@[atomic] +!g <- a.")
    assert p.label.functor == "" and p.has_annot("atomic")
    assert plan("+!g <- a.").label is None


def test_the_six_triggers():
    got = [(p.trigger.op, p.trigger.kind) for p in program("+b. -b. +!g. -!g. +?t. -?t.").plans]
    assert got == [("+", "belief"), ("-", "belief"), ("+", "achieve"), ("-", "achieve"), ("+", "test"), ("-", "test")]


def test_a_context_is_a_condition_term_and_none_without_one():
    p = plan("+!g : a & not b(X) <- c.")
    assert p.context.op == "&"
    assert plan("+!g <- c.").context is None


def test_body_steps_are_the_nodes_of_their_kinds():
    steps = body("a(1); .print(x); .math.foo; !g; !!h; ?t(X); +b; +<c; +>d; -e; -+f(2); X = 1 + 2; X > 3; V")
    kinds = [type(s).__name__ for s in steps]
    assert kinds == ["Action", "Internal", "Internal", "Achieve", "Achieve", "Test", "AddBelief", "AddBelief",
                     "AddBelief", "DelBelief", "Replace", "Check", "Check", "PlanGoal"]
    assert [steps[3].new, steps[4].new] == [False, True]
    assert [s.where for s in steps[6:9]] == ["start", "start", "end"]  # Jason adds `+b` at the start


def test_a_test_goal_may_be_a_formula():
    (step,) = body("?(a & X > 1)")
    assert type(step) is P.Test and step.literal.op == "&"


def test_if_elif_else_while_and_for_with_their_bodies_and_semicolons_optional_after_blocks():
    steps = body("if (x) { a } elif (y) { b; c; } else { d } while (w) { e } for (.member(M, L)) { f }; g")
    cond, loop, each, last = steps
    assert [to_text(c) for c, _ in cond.branches] == ["x", "y"] and len(cond.branches[1][1]) == 2
    assert [type(s) for s in cond.otherwise] == [P.Action]
    assert type(loop) is P.While and type(each) is P.For and each.condition.functor == ".member"
    assert type(last) is P.Action
    (empty,) = body("if (x) { }")
    assert empty.branches[0][1] == () and empty.otherwise == ()


def test_a_leading_true_step_is_dropped_and_a_trailing_semicolon_is_allowed():
    assert [to_text(s.term) for s in body("true; a;")] == ["a"]


def test_adding_and_removing_plans_and_rules_with_braces():
    add, remove, rule, unrule = body("+{ +!h <- a }; -{ +!h <- a }; +{ p(X) :- q(X) }; -{ p(X) :- q(X) }")
    assert add.term.functor == ".add_plan" and to_text(add.term.args[1:]) == "[self,begin]"
    assert remove.term.functor == ".remove_plan"
    assert type(rule) is P.AddBelief and type(rule.literal.value) is P.Rule
    assert type(unrule) is P.DelBelief


def test_the_same_variable_name_in_a_plan_and_its_plan_term_is_one_variable():
    p = plan("+!g(X) <- .add_plan({ +!h <- .print(X) }).")
    inner = p.body[0].term.args[0].value
    assert inner.body[0].term.args[0] is p.trigger.literal.args[0]


def test_step_spans_are_where_the_steps_are_written():
    steps = plan("+!g <-\n    a;\n    .print(b).").body
    assert [(s.span.line, s.span.column, s.span.end_column) for s in steps] == [(2, 5, 6), (3, 5, 14)]


def test_a_meta_event_plan_is_a_plan_for_a_goals_change_of_state():
    result = parse_text("^!g[state(S)] <- a.", "t.asl")
    assert result.ok and result.program.plans[0].trigger.op == "^"
    assert result.diagnostics == []


def test_register_function_makes_a_function_of_a_rule():
    prog = program('{ register_function("my.h", 2, "h") }\nh(A, B, C) :- C = A + B.\n+!g <- X = my.h(1, 2).')
    assert prog.functions == {"my.h": (2, "h")}
    assert prog.plans[0].body[0].formula.args[1] == Arith("my.h", (1, 2))


def test_an_atom_namespace_is_kept_in_the_functor():
    assert parse_term("family::brother(bob)").functor == "family::brother"
    assert parse_term("default::b").functor == "b"


# ---------------------------------------------------------------- includes


def test_includes_are_found_beside_the_includer_through_the_source_path_and_by_their_place_in_a_jar():
    result = parse_file(str(DATA / "includes.asl"), source_path=[str(DATA / "agents")])
    assert result.diagnostics == []
    assert [to_text(b) for b in result.program.beliefs] == ["beside", "helper", "from_jar", "mine"]
    assert result.program.plans[0].span.file.endswith("helper.asl")


def test_an_include_not_found_is_an_error_at_the_directive():
    d = error('a.\n{ include("nowhere.asl") }\n')
    assert (d.span.line, d.span.column) == (2, 1) and "cannot find `nowhere.asl`" in d.message


def test_a_file_that_includes_itself_is_an_error():
    result = parse_file(str(DATA / "cycle_a.asl"))
    (d,) = result.diagnostics
    assert result.program is None and "includes itself (cycle_a.asl -> cycle_b.asl -> cycle_a.asl)" in d.message
    assert d.span.file.endswith("cycle_b.asl") and d.span.line == 2


# ---------------------------------------------------------------- syntax errors


@pytest.mark.parametrize(
    "text, line, column, message",
    [
        ("+!g <- .print(a)\n+!h <- b.\n", 1, 17, "expected `.` at the end of the plan"),
        ("+!g <- a\n", 1, 9, "expected `.` at the end of the plan"),
        ("b(1)\nc(2).\n", 1, 5, "expected `.` at the end of the belief"),
        ("+!g <- a\n    b.\n", 1, 9, "expected `;` between two steps of the body"),
        ("+!g :- a.\n", 1, 5, "expected `<-` before the plan's body: `:-` is for rules"),
        ("p(X) <- q(X).\n", 1, 6, "`<-` begins a plan's body, but this belief is not a plan"),
        ("+!g <- if (x) { a\n", 1, 15, "the `{` at 1:15 is not closed"),
        ('+!g <- .print("abc).\n', 1, 15, "this string is not closed"),
        ("/* abc\nb.\n", 1, 1, "this comment is not closed"),
        ("+!g <- .print(a].\n", 1, 16, "expected `)` to close the `(` at 1:14, not `]`"),
        ("+!g <- 3.\n", 1, 8, "this is a value, not a step of the body"),
        ("X.\n", 1, 1, "a belief cannot be a variable"),
        ("+!g <- a # b.\n", 1, 10, "unexpected character `#`"),
    ],
)
def test_syntax_errors_are_at_their_place_in_plain_words(text, line, column, message):
    d = error(text)
    assert (d.span.file, d.span.line, d.span.column) == ("t.asl", line, column)
    assert d.message == message


def test_an_unclosed_bracket_is_named_in_the_hint():
    d = error("+!g <- .print(a;\n b.\n")
    assert d.message == "unexpected `;`: expected `,` or `)`" and d.hint == "the `(` at 1:14 is not closed"


@pytest.mark.parametrize(
    "text, what",
    [
        ("+!g <- (!a ||| !b).\n", "forks"),
        ("+!g <- a. { +!h <- b. }\n", "sub-plans"),
        ("+!g : a <: b <- c.\n", "goal conditions"),
        ("{ begin mg(x) }\n", "directive blocks"),
        ("{ namespace(ns) }\n", "the directive `{ namespace }`"),
        ("+!g <- X = Y::b.\n", "a variable as a namespace"),
        ("+!g <- ?~X.\n", "a negated variable"),
    ],
)
def test_constructs_outside_the_subset_are_not_supported_yet_at_their_place(text, what):
    d = error(text)
    assert d.message.startswith(f"not supported yet: {what}") and d.span.line == 1


def test_each_bad_clause_is_reported_and_the_others_still_read():
    result = parse_text("X.\nb.\nY.\n", "t.asl")
    assert [d.span.line for d in result.diagnostics] == [1, 3] and result.program is None


def test_parse_term_and_parse_plan_raise_syntax_errors_with_spans():
    with pytest.raises(ProfetaSyntaxError) as caught:
        parse_term("f(a")
    assert caught.value.span.column == 2 and caught.value.message == "the `(` at 1:2 is not closed"
    with pytest.raises(ProfetaSyntaxError):
        parse_plan("+!g <- ")


def test_parse_plan_takes_a_plan_with_or_without_its_final_dot():
    assert str(parse_plan("+!g(X) : X > 1 <- .print(X)").trigger) == "+!g(X)"
    assert parse_plan("+b <- a.").body[0].term == Struct("a")


# ---------------------------------------------------------------- projects


def test_a_project_lists_its_environment_and_agents_with_copies_options_and_sources():
    result = parse_mas2j(str(DATA / "project.mas2j"))
    proj = result.project
    assert proj.name == "shop" and proj.infrastructure == "Local"
    assert (proj.environment.class_name, proj.environment.args) == ("shop.World", (3, "open", ["a", "b"]))
    seller, buyer, helper = proj.agents
    assert (seller.name, seller.copies, seller.goals) == ("seller", 2, "open")
    assert seller.beliefs == "stock(10), price(tea, 2)"
    assert Path(seller.source) == DATA / "seller.asl"
    assert Path(buyer.source) == DATA / "agents" / "helper.asl"
    assert Path(helper.source) == DATA / "agents" / "helper.asl"  # through aslSourcePath
    assert seller.span.line == 6


def test_project_settings_not_used_here_are_warnings():
    result = parse_mas2j(str(DATA / "project.mas2j"))
    assert {d.severity for d in result.diagnostics} == {Severity.WARNING}
    assert sorted(d.span.line for d in result.diagnostics) == [7, 9]


def test_an_agent_whose_source_is_missing_is_an_error_at_its_line():
    (d,) = parse_mas2j(str(DATA / "missing_agent.mas2j")).diagnostics
    assert d.severity is Severity.ERROR and d.span.line == 2 and "`ghost.asl`" in d.message


def test_a_project_that_does_not_parse_has_no_project(tmp_path):
    f = tmp_path / "bad.mas2j"
    f.write_text("MAS x {\n  agents: a\n}\n")
    result = parse_mas2j(str(f))
    assert result.project is None and result.diagnostics[0].span.line == 3
