"""Jason's internal actions and arithmetic functions that need no agent (profeta_lang.engine.asl.stdlib).

Each action as its ``jason/stdlib/<name>.java`` defines it: its solutions (and
their order where it backtracks), when it fails, and the error it raises for
wrong arguments; the standard order of terms; what ``.print`` writes; the
arithmetic functions through ``terms.resolve``. The expectations marked
"Jason's test" are those of Jason's own ``src/test/jason/asl/stdlib`` programs.
"""

from __future__ import annotations

import math
import random
from types import SimpleNamespace

import pytest

from profeta_lang.core.clock import VirtualClock
from profeta_lang.engine.asl.stdlib import (
    FUNCTIONS,
    REGISTRY,
    AslActionError,
    JavaRandom,
    internal,
    print_args,
    sort_key,
)
from profeta_lang.engine.asl.terms import (
    FUNCTION_CONTEXT,
    Arith,
    Partial,
    PlanTerm,
    Struct,
    Var,
    atom,
    resolve,
)

a, b, c, d = atom("a"), atom("b"), atom("c"), atom("d")


def s(functor, *args, annots=(), neg=False):
    return Struct(functor, args, annots, neg)


def ctx(seed=None, **more):
    return SimpleNamespace(random=JavaRandom(seed), **more)


def solutions(name, *args, env=None, context=None):
    """Every solution of the action, as the list of its bindings dicts."""
    return list(REGISTRY[name](args, env or {}, context or ctx(1)))


def holds(name, *args, env=None, context=None):
    return bool(solutions(name, *args, env=env, context=context))


def values(name, var, *args, env=None, context=None):
    """What ``var`` is bound to in each solution, in order."""
    return [resolve(var, e) for e in solutions(name, *args, env=env, context=context)]


def value(name, var, *args, **kw):
    (v,) = values(name, var, *args, **kw)
    return v


def error_of(name, *args, context=None):
    with pytest.raises(AslActionError) as info:
        solutions(name, *args, context=context)
    return info.value


# ---------------------------------------------------------------- the registry


def test_a_registered_action_is_called_with_unresolved_args_and_yields_bindings():
    X, Y = Var("X"), Var("Y")
    env = {Y: (a, b)}
    (e,) = solutions(".length", Y, X, env=env)
    assert e[X] == 2 and env == {Y: (a, b)}  # a new dict: the caller's bindings are untouched


def test_a_call_with_the_wrong_number_of_arguments_is_a_wrong_arguments_error():
    e = error_of(".length", (a,))
    assert e.error == "wrong_arguments"
    assert "'length' has not received the required number of argument(s). 2 arguments are expected." in e.message
    assert "From 2 to 4 arguments" in error_of(".substring", "a").message


def test_internal_registers_a_new_action_with_its_arity():
    @internal(".test_twice", arity=(1, 2))
    def twice(args, env, context):
        """``.test_twice(X)``: holds twice."""
        return (env, env)

    try:
        assert len(solutions(".test_twice", a)) == 2
        assert REGISTRY[".test_twice"].accepts(2) and not REGISTRY[".test_twice"].accepts(3)
        assert "holds twice" in REGISTRY[".test_twice"].doc
    finally:
        del REGISTRY[".test_twice"]


def test_every_action_and_function_says_what_it_does():
    assert all(ia.doc for ia in REGISTRY.values())
    assert all(fn.doc for fn in FUNCTIONS.values())


def test_wrong_kinds_of_argument_raise_at_the_call_even_for_backtracking_actions():
    it = None
    with pytest.raises(AslActionError):
        it = REGISTRY[".member"]((Var("X"), a), {}, ctx())
    assert it is None


# ---------------------------------------------------------------- lists


def test_length_of_lists_and_strings_and_fails_for_other_terms():
    X = Var("X")
    assert value(".length", X, (a, b, c), X) == 3
    assert value(".length", X, "abc", X) == 3
    assert not holds(".length", "a", 2)
    assert not holds(".length", a, X)
    assert value(".length", X, Partial((a, b), Var("T")), X) == 2


def test_member_checks_and_backtracks_over_each_item_that_unifies():
    X = Var("X")
    assert holds(".member", c, (a, b, c))
    assert not holds(".member", 3, (a, b, c))
    assert values(".member", X, X, (a, b, c)) == [a, b, c]
    assert values(".member", X, s("p", X), (s("p", 1), s("q", 2), s("p", 3))) == [1, 3]


def test_member_with_an_annotated_pattern_keeps_the_items_that_have_the_annotation():
    # as Jason's test's .member(Label[test], LL): the pattern's annotations a subset of the item's
    test, atomic = atom("test"), atom("atomic")
    X = Var("X")
    ll = (s("p", 1, annots=(test,)), s("p", 2, annots=(atomic,)), s("p", 3, annots=(atomic, test)), s("p", 4))
    assert values(".member", X, s("p", X, annots=(test,)), ll) == [1, 3]
    assert values(".member", X, s("p", X), ll) == [1, 2, 3, 4]


def test_member_of_something_that_is_no_list_is_a_wrong_arguments_error():
    assert error_of(".member", a, b).error == "wrong_arguments"
    assert error_of(".member", a, Var("L")).error == "wrong_arguments"


def test_concat_joins_lists():
    X = Var("X")
    assert value(".concat", X, (a, b, c), (d,), (atom("f"), atom("g")), X) == (a, b, c, d, atom("f"), atom("g"))
    assert holds(".concat", (a,), (b,), (a, b))
    assert not holds(".concat", (a,), (b,), (b, a))


def test_concat_does_not_split_a_list_it_has_no_backtracking():
    L1 = Var("L1")
    assert not holds(".concat", L1, (b,), (a, b))


def test_concat_of_other_terms_joins_their_texts_as_a_string():
    X = Var("X")
    assert value(".concat", X, "a", "b", X) == "ab"
    assert not holds(".concat", "a", "b", "a")
    assert value(".concat", X, "a b", 1, a, X) == "a b1a"
    assert value(".concat", X, "a", "b", "c", "d", X) == "abcd"
    assert value(".concat", X, "x = ", s("f", 1.5, "s"), X) == 'x = f(1.5,"s")'
    assert holds(".concat", "a", "b", atom("ab"))  # Jason compares with the last argument's text


def test_concat_of_lists_with_a_wrong_argument_raises():
    assert error_of(".concat", (a,), b, Var("X")).error == "wrong_arguments"
    assert error_of(".concat", (a,), (b,), c).error == "internal_action"


def test_nth_gets_an_item_of_a_list_or_a_string():
    X = Var("X")
    assert value(".nth", X, 0, (a, b, c), X) == a
    assert value(".nth", X, 2, (a, b, c), X) == c
    assert value(".nth", X, 2, "abc", X) == "c"
    assert not holds(".nth", 0, (a, b, c), d)
    assert holds(".nth", 0, (a, b, c), a)


def test_nth_with_the_index_unbound_backtracks_over_the_positions():
    I, X = Var("I"), Var("X")
    assert values(".nth", I, I, (a, b, c, a, atom("e")), a) == [0, 3]
    assert [(resolve(I, e), resolve(X, e)) for e in solutions(".nth", I, (a, b), X)] == [(0, a), (1, b)]


def test_nth_out_of_bounds_or_of_no_list_raises():
    assert "out of bounds (3)" in error_of(".nth", 5, (a, b, c), Var("X")).message
    assert error_of(".nth", a, (a,), Var("X")).error == "wrong_arguments"
    assert error_of(".nth", 0, a, Var("X")).error == "wrong_arguments"


def test_sort_orders_in_the_standard_order_keeping_duplicates():
    X = Var("X")
    mixed = (b, "b", 3, (a,), s("a", 1), a, 1.5, "a", (), s("a", 0, 9), a)
    assert value(".sort", X, mixed, X) == (1.5, 3, "a", "b", (), (a,), a, a, s("a", 0, 9), s("a", 1), b)
    assert value(".sort", X, (), X) == ()
    assert error_of(".sort", a, X).error == "wrong_arguments"


def test_reverse_of_lists_strings_and_lists_with_a_tail():
    X, T = Var("X"), Var("T")
    assert value(".reverse", X, (a, b, c), X) == (c, b, a)
    assert value(".reverse", X, "abc", X) == "cba"
    assert value(".reverse", X, Partial((a, b), T), X) == Partial((b, a), T)
    assert error_of(".reverse", a, X).error == "wrong_arguments"
    assert error_of(".reverse", (a,), "x").error == "wrong_arguments"


def test_min_and_max_in_the_standard_order_and_fail_for_the_empty_list():
    X = Var("X")
    assert value(".min", X, (c, 3, b, "z"), X) == 3
    assert value(".max", X, (c, 3, b, "z"), X) == c
    assert value(".max", X, (s("p", 1), s("p", 3), s("p", 2)), X) == s("p", 3)
    assert not holds(".min", (), X)
    assert error_of(".min", a, X).error == "wrong_arguments"


def test_min_of_equal_items_is_the_first_one():
    X = Var("X")
    assert type(value(".min", X, (2, 1, 3, 1.0), X)) is int
    assert type(value(".max", X, (2.0, 1, 2), X)) is float


def test_min_over_a_query_asks_the_agent_to_solve_it():
    V, X = Var("V"), Var("X")
    query = s("p", V)
    answers = [{V: 5}, {V: 2}, {V: 7}]
    solver = ctx(solve=lambda formula, env: iter([{**env, **ans} for ans in answers]))
    assert value(".min", X, V, query, X, context=solver) == 2
    assert value(".max", X, V, query, X, context=solver) == 7
    assert "needs the agent" in error_of(".min", V, query, X).message


def test_delete_items_that_unify_the_first_match_fixes_the_bindings():
    X, R = Var("X"), Var("R")
    assert value(".delete", R, a, (a, b, a, c), R) == (b, c)
    assert value(".delete", R, s("p", X), (s("p", 1), s("p", 2), s("p", 1)), R) == (s("p", 2),)
    assert value(".delete", R, 1, (a, b, c), R) == (a, c)
    assert value(".delete", R, 1, 3, (a, b, c, d), R) == (a, d)


def test_delete_from_strings_by_position_or_by_regular_expression():
    R = Var("R")
    assert value(".delete", R, "b", "abcb", R) == "ac"
    assert value(".delete", R, "[0-9]", "a1b22", R) == "ab"
    assert value(".delete", R, 0, "abc", R) == "bc"
    assert value(".delete", R, 1, 2, "abc", R) == "ac"
    assert value(".delete", R, 9, "abc", R) == "abc"  # out of bounds: the string as it is
    assert value(".delete", R, "b", atom("abc"), R) == "ac"


def test_union_intersection_difference_are_sorted_sets():
    R = Var("R")
    assert value(".union", R, (c, a, b), (d, a), R) == (a, b, c, d)
    assert value(".intersection", R, (c, a, b, a), (b, a, d), R) == (a, b)
    assert value(".difference", R, (c, a, b, a), (b, d), R) == (a, c)
    assert value(".union", R, (1, 2), (2.0,), R) == (1, 2)
    assert error_of(".union", a, (b,), R).error == "wrong_arguments"
    assert error_of(".difference", (a,), (b,), c).error == "wrong_arguments"


def test_sublist_backtracks_longest_first_from_each_start_and_the_empty_one_last():
    S = Var("S")
    assert values(".sublist", S, S, (a, b, c)) == [(a, b, c), (a, b), (a,), (b, c), (b,), (c,), ()]
    assert holds(".sublist", (b, c), (a, b, c, d))
    assert not holds(".sublist", (a, c), (a, b, c))
    assert error_of(".sublist", a, (a,)).error == "wrong_arguments"


def test_prefix_and_suffix_of_lists_and_strings():
    P = Var("P")
    assert values(".prefix", P, P, (a, b, c)) == [(a, b, c), (a, b), (a,), ()]
    assert values(".suffix", P, P, (a, b, c)) == [(a, b, c), (b, c), (c,), ()]
    assert values(".prefix", P, P, "ab") == ["ab", "a", ""]
    assert values(".suffix", P, P, "ab") == ["ab", "b", ""]
    assert holds(".prefix", (a,), (a, b)) and not holds(".suffix", (a,), (a, b))
    assert error_of(".prefix", P, a).error == "wrong_arguments"


def test_empty_holds_for_the_empty_list_and_string_only():
    assert holds(".empty", ()) and holds(".empty", "")
    assert not holds(".empty", (a,)) and not holds(".empty", "x") and not holds(".empty", a)


def test_shuffle_draws_from_the_agents_generator_as_javas_collections_shuffle():
    X = Var("X")
    shuffled = value(".shuffle", X, tuple(range(10)), X, context=ctx(1))
    assert shuffled == (6, 9, 7, 8, 4, 2, 0, 3, 1, 5)  # Collections.shuffle(0..9, new Random(1)) in Java
    assert sorted(value(".shuffle", X, (a, b, c), X), key=sort_key) == [a, b, c]


# ---------------------------------------------------------------- strings


def test_substring_as_jasons_test_checks_it():
    X = Var("X")
    assert not holds(".substring", "b", "aaa")
    assert not holds(".substring", "b", "aaa", X)
    assert holds(".substring", "a", "bbacc")
    assert not holds(".substring", "z", "bbacc")
    assert values(".substring", X, "a", "abbacca", X) == [0, 3, 6]
    assert not holds(".substring", "a", "bbacc", 0)
    assert value(".substring", X, s("a", 10), s("b", atom("t1"), s("a", 10)), X) == 5
    assert value(".substring", X, s("a", 10), s("b", "t1,a(10),kk"), X) == 6
    assert value(".substring", X, X, s("a", 10, 20), 5) == "20)"
    assert value(".substring", X, s("a", 10, 20), X, 5) == "20)"  # kept by Jason "for compatibility"
    assert holds(".substring", "20)", s("a", 10, 20), 5, 7)
    assert value(".substring", X, X, s("a", 10, 20), 5, 7) == "20"


def test_substring_with_an_end_position_gives_the_index_of_the_last_character():
    P, E = Var("P"), Var("E")
    sols = solutions(".substring", "ab", "xabab", P, E)
    assert [(e[P], e[E]) for e in sols] == [(1, 2), (3, 4)]


def test_substring_starts_with_and_ends_with_idioms():
    assert holds(".substring", "test", "test_ss", 0) and not holds(".substring", "test", "somess_test_abc", 0)
    assert holds(".substring", "ee", "test_ee", len("test_ee") - 2)


def test_substring_out_of_the_string_raises():
    assert error_of(".substring", Var("X"), "abc", 5)


def test_lower_and_upper_case_of_strings_and_other_terms():
    X = Var("X")
    assert value(".lower_case", X, "AbC", X) == "abc"
    assert value(".upper_case", X, s("f", atom("x"), "y"), X) == 'F(X,"Y")'


def test_replace_takes_a_regular_expression_and_javas_group_references():
    X = Var("X")
    assert value(".replace", X, "banana", "an", "o", X) == "booa"
    assert value(".replace", X, "2024-05", "([0-9]+)-([0-9]+)", "$2/$1", X) == "05/2024"
    assert value(".replace", X, "a.b", "\\.", "\\$", X) == "a$b"
    assert "regular expression" in error_of(".replace", "a", "(", "b", X).message


def test_term2string_writes_a_term_and_reads_one_with_the_agents_parser():
    T, S = Var("T"), Var("S")
    assert value(".term2string", S, s("f", a, "x", 2.0), S) == 'f(a,"x",2)'
    assert holds(".term2string", s("f", a), "f(a)")
    assert not holds(".term2string", s("f", a), "f(b)")
    reader = ctx(parse_term=lambda text: s("parsed", text) if text.startswith("g") else 1 / 0)
    assert value(".term2string", T, T, "g(1)", context=reader) == s("parsed", "g(1)")
    assert value(".term2string", T, T, "not a term", context=reader) == atom("not a term")
    assert "no parser" in error_of(".term2string", T, "g(1)").message


# ---------------------------------------------------------------- types (Jason's atom, structure, type tests)


@pytest.mark.parametrize("term, names", [
    (s("b", 10), ["literal", "structure", "ground"]),
    (b, ["atom", "literal", "structure", "ground"]),
    (s("b", neg=True), ["literal", "structure", "ground"]),
    (10, ["number", "ground"]),
    ("home page", ["string", "ground"]),
    (Var("X"), ["free"]),
    (s("a", Var("X")), ["literal", "structure"]),
    (s("a", annots=(Var("X"),)), ["literal", "structure"]),
    ((a, b, c), ["list", "structure", "ground"]),
    ((a, s("c", Var("X"))), ["list", "structure"]),
    ((), ["list", "structure", "ground"]),
    (PlanTerm(None, "a; b"), ["literal", "structure", "plan", "ground"]),
])
def test_type_backtracks_over_the_type_names_in_jasons_order(term, names):
    T = Var("T")
    assert [t.functor for t in values(".type", T, term, T)] == names
    for name in names:
        assert holds(".type", term, atom(name))
    assert not holds(".type", term, atom("set"))


def test_type_checks_as_jasons_own_tests():
    X, Y, Z = Var("X"), Var("Y"), Var("Z")
    env = {Y: "a string", Z: atom("atom")}
    assert holds(".type", Y, atom("string"), env=env) and not holds(".type", Z, atom("string"), env=env)
    assert holds(".type", Z, atom("atom"), env=env) and not holds(".type", X, atom("ground"), env=env)
    assert not holds(".type", s("a", annots=(X,)), atom("atom"))
    assert not holds(".type", "atom", atom("atom"))  # a string is no type name


@pytest.mark.parametrize("name, yes, no", [
    (".atom", [b, atom("atom")], [s("b", 10), s("b", neg=True), 10, "home page", Var("X"), s("a", Var("X")),
                                  s("a", annots=(Var("X"),)), (a, b, c)]),
    (".structure", [s("b", 10), b, s("a", Var("X")), (a, b, c), (a, b, s("c", Var("X")))],
     [10, "home page", Var("X")]),
    (".literal", [s("b", 10), b, s("a", Var("X")), s("b", neg=True)], [10, "Jason", Var("X"), (a, b, c)]),
    (".list", [(a, b, c), (), Partial((a,), Var("T"))], [10, "home page", Var("X"), s("a", Var("X"))]),
    (".ground", [s("b", 10), b, s("b", neg=True), 10, "home page", (a, b, c)],
     [Var("X"), s("a", Var("X")), s("a", annots=(Var("X"),)), (a, b, s("c", Var("X")))]),
    (".number", [10, -400, 1.5], [s("b", 10), b, "home page", Var("X"), (1, 2)]),
    (".string", ["home page", ""], [s("b", 10), b, Var("X"), atom("atom")]),
])
def test_the_type_tests(name, yes, no):
    assert all(holds(name, t) for t in yes)
    assert not any(holds(name, t) for t in no)


def test_a_type_test_reads_a_bound_variables_value():
    Y = Var("Y")
    assert holds(".string", Y, env={Y: "a string"})
    assert holds(".number", Y, env={Y: Arith("+", (1, 2))})


# ---------------------------------------------------------------- numbers, random


def test_random_numbers_are_in_zero_to_one():
    X = Var("X")
    xs = values(".random", X, X, 5)
    assert len(xs) == 5 and all(0 <= x < 1 for x in xs)
    assert 0 <= value(".random", X, X) < 1


def test_random_with_zero_backtracks_without_end_drawing_only_when_asked():
    X = Var("X")
    it = REGISTRY[".random"]((X, 0), {}, ctx(3))
    draws = [next(it)[X] for _ in range(100)]
    assert len(set(draws)) == 100 and any(0.7 < x < 0.8 for x in draws)


def test_random_item_of_a_list():
    X = Var("X")
    assert value(".random", X, (a, b, c), X) in (a, b, c)
    assert len(values(".random", X, (a, b, c), X, 4)) == 4
    assert not holds(".random", (), X)


def test_random_with_wrong_arguments_raises():
    X = Var("X")
    assert error_of(".random", 0.5).error == "wrong_arguments"
    assert error_of(".random", X, a).error == "wrong_arguments"
    assert error_of(".random", (a,), b).error == "wrong_arguments"
    assert error_of(".random", (a,), X, b).error == "wrong_arguments"


def test_set_random_seed_gives_javas_numbers_as_jasons_test_expects():
    # Jason's test: after .set_random_seed(20), math.random(10) is 7.320, then .random gives 0.206, 0.793, 0.163
    agent = ctx()
    X = Var("X")
    assert holds(".set_random_seed", 20, context=agent)
    token = FUNCTION_CONTEXT.set(agent)
    try:
        first = resolve(Arith("math.random", (10,)), {})
    finally:
        FUNCTION_CONTEXT.reset(token)
    assert first == pytest.approx(7.320, abs=0.01)
    drawn = [value(".random", X, X, context=agent) for _ in range(3)]
    assert drawn == pytest.approx([0.206, 0.793, 0.163], abs=0.001)


def test_the_java_generator_is_a_python_random_with_javas_sequence():
    r = JavaRandom(42)
    assert isinstance(r, random.Random)
    assert [r.randrange(10) for _ in range(5)] == [0, 3, 8, 4, 0]  # new Random(42).nextInt(10), five times
    r.seed(42)
    assert r.next_int(10) == 0
    state = r.getstate()
    x = r.random()
    r.setstate(state)
    assert r.random() == x


def test_range_checks_and_backtracks_with_a_step():
    X = Var("X")
    assert holds(".range", 3, 1, 5) and not holds(".range", 6, 1, 5)
    assert values(".range", X, X, 1, 5) == [1, 2, 3, 4, 5]
    assert values(".range", X, X, -3, 1) == [-3, -2, -1, 0, 1]
    assert values(".range", X, X, 1, 10, 4) == [1, 5, 9]
    assert values(".range", X, X, 5, 1, -2) == [5, 3, 1]
    assert error_of(".range", X, a, 3).error == "wrong_arguments"


# ---------------------------------------------------------------- annotations, copies, time


def test_add_annot_to_a_literal_or_to_each_literal_of_a_list():
    R = Var("R")
    src = s("source", atom("bob"))
    assert value(".add_annot", R, s("p", 1), src, R) == s("p", 1, annots=(src,))
    assert value(".add_annot", R, (a, "x", s("q", annots=(atom("z"),))), atom("m"), R) == (
        s("a", annots=(atom("m"),)), "x", s("q", annots=(atom("m"), atom("z"))))
    assert value(".add_annot", R, s("p", annots=(atom("m"),)), atom("m"), R) == s("p", annots=(atom("m"),))


def test_add_nested_source_nests_the_old_sources():
    R = Var("R")
    old = s("source", atom("alice"))
    got = value(".add_nested_source", R, s("p", annots=(old, atom("x"))), atom("bob"), R)
    assert got == s("p", annots=(s("source", atom("bob"), annots=(old,)), atom("x")))
    assert value(".add_nested_source", R, s("q"), atom("self"), R) == s("q", annots=(s("source", atom("self")),))


def test_copy_term_renames_the_free_variables():
    X, C = Var("X"), Var("C")
    copy = value(".copy_term", C, s("p", X, X, a), C)
    assert copy.args[0] is copy.args[1] and copy.args[0] is not X and copy.args[2] == a
    assert error_of(".copy_term", 3, C).error == "wrong_arguments"


def test_date_and_time_on_a_virtual_clock_read_it_from_the_epoch():
    Y, M, D, H, Mi, S, Ms, T = (Var(n) for n in "Y M D H Mi S Ms T".split())
    clock = VirtualClock(start=86400 * 365 + 3600 * 13 + 60 * 5 + 7.25)  # 1971-01-01 13:05:07.250 UTC
    agent = ctx(clock=clock)
    (e,) = solutions(".date", Y, M, D, context=agent)
    assert (e[Y], e[M], e[D]) == (1971, 1, 1)
    (e,) = solutions(".time", H, Mi, S, Ms, context=agent)
    assert (e[H], e[Mi], e[S], e[Ms]) == (13, 5, 7, 250)
    assert value(".nano_time", T, T, context=agent) == round(clock.now() * 1e9)
    assert not holds(".date", 1970, M, D, context=agent)


def test_date_and_time_on_the_real_clock_are_plausible():
    Y, M, D, H, Mi, S = (Var(n) for n in "Y M D H Mi S".split())
    (e,) = solutions(".date", Y, M, D)
    assert e[Y] >= 2024 and 1 <= e[M] <= 12 and 1 <= e[D] <= 31
    (e,) = solutions(".time", H, Mi, S)
    assert 0 <= e[H] < 24 and 0 <= e[Mi] < 60 and 0 <= e[S] < 62


# ---------------------------------------------------------------- the standard order


def test_the_standard_order_of_terms():
    X, T, anon = Var("X"), Var("T"), Var("_")
    ordered = [-1, 0.5, 2, '"', "a b", "a", "b", (), (1,), (a,), (a, b), Partial((a,), T), (b,),
               a, s("a", annots=(b,)), s("a", 1), s("a", 1, 2), s("a", 2), s("a", neg=True), b, X, anon]
    shuffled = list(reversed(ordered))
    random.Random(4).shuffle(shuffled)
    got = sorted(shuffled, key=sort_key)
    assert [sort_key(t) for t in got] == [sort_key(t) for t in ordered]


def test_sort_orders_a_mixed_list_as_jason_3_3_does():
    # The list below sorted by Jason 3.3.0's .sort (Collections.sort with its compareTo), printed by Jason.
    X, Y, T = Var("X"), Var("Y"), Var("T")
    mixed = (b, "b", 3, (a,), s("a", 1), a, 1.5, "a", (), s("a", 0, 9), a, s("a", neg=True), s("a", annots=(b,)),
             X, Var("_"), Partial((a,), T), (a, b), "a b", '"', (1,), s("a", 1, 2), s("a", 2), s("f", "s", atom("t")),
             (a, X), s("a", annots=(c,)), s("a", annots=(b, c)), s("a", 1, neg=True), s("a", X), s("a", Var("_")), Y)
    R = Var("R")
    assert print_args((value(".sort", R, mixed, R),)) == (
        '[1.5,3,""","a b","a","b",[],[1],[a],[a,b],[a,X],[a|T],a,a,a[b],a[b,c],a[c],a(0,9),a(1),a(1,2),a(2),'
        'a(X),a(_),~a,~a(1),b,f("s",t),X,Y,_]')


def test_equal_numbers_have_one_place_in_the_order():
    assert sort_key(1) == sort_key(1.0)
    assert sort_key(s("p", annots=(a, b))) == sort_key(s("p", annots=(b, a)))


# ---------------------------------------------------------------- what .print writes


def test_print_args_concatenates_print_texts():
    X = Var("X")
    assert print_args(("x = ", 3, ", y = ", 2.0, " ", 2.5)) == "x = 3, y = 2 2.5"
    assert print_args(("list ", (a, "b", 1.0), " struct ", s("f", "s", atom("t")))) == 'list [a,"b",1] struct f("s",t)'
    assert print_args((s("b", 1, annots=(s("source", atom("self")),)),)) == "b(1)[source(self)]"
    assert print_args((X,)) == "X<no-value>"
    assert print_args(("v: ", X), {X: "text"}) == "v: text"
    assert print_args(()) == ""
    assert print_args((Partial((a,), Var("T")),)) == "[a|T]"


# ---------------------------------------------------------------- arithmetic functions


def ev(op, *args):
    return resolve(Arith(op, args), {})


def test_functions_evaluate_inside_expressions():
    X = Var("X")
    assert resolve(Arith("+", (Arith("math.sqrt", (16,)), 1)), {}) == 5
    assert resolve(Arith("math.abs", (X,)), {X: -3}) == 3
    assert ev("math.max", 2, 7.5) == 7.5 and ev("math.min", 2, 7.5) == 2
    assert ev("math.max", (3, a, 9, 1)) == 9 and ev("math.min", (3, 9, 1)) == 1
    assert ev(".length", (a, b)) == 2 and ev(".length", "hello") == 5
    assert ev("math.sum", (1, 2, 3.5)) == 6.5 and ev("math.average", (1, 2)) == 1.5
    assert ev("math.pi") == math.pi and ev("math.e") == math.e
    assert ev("math.floor", 2.7) == 2 and ev("math.ceil", 2.1) == 3
    assert type(ev("math.floor", 2.7)) is int  # integral results print without .0


def test_functions_with_javas_meaning_where_python_differs():
    assert ev("math.round", 2.5) == 3 and ev("math.round", -2.5) == -2 and ev("math.round", 0.49) == 0
    assert math.isnan(ev("math.sqrt", -1))
    assert ev("math.log", 0) == -math.inf
    assert ev("math.max", (-1, -2)) == 5e-324  # Jason starts from Double.MIN_VALUE
    assert math.isnan(ev("math.average", ()))


def test_median_mean_and_std_dev():
    assert ev("math.median", (1, 3)) == 2 and ev("math.median", (3, 1, 1)) == 1
    assert ev("math.mean", (1, 2, 6)) == 3
    assert ev("math.std_dev", (2, 4, 4, 4, 5, 5, 7, 9)) == pytest.approx(2.138, abs=0.001)


def test_a_function_that_cannot_be_evaluated_stays_an_expression():
    X = Var("X")
    assert ev("math.median", ()) == Arith("math.median", ((),))  # Jason's test: an error, the plan fails
    assert ev("math.median", (1, a)) == Arith("math.median", ((1, a),))
    assert ev("math.abs", a) == Arith("math.abs", (a,))
    assert resolve(Arith("math.abs", (X,)), {}) == Arith("math.abs", (X,))
    assert ev("math.abs", 1, 2) == Arith("math.abs", (1, 2))  # wrong number of arguments


def test_math_random_draws_from_the_evaluating_agents_generator():
    agent = ctx(20)
    token = FUNCTION_CONTEXT.set(agent)
    try:
        assert ev("math.random", 10) == pytest.approx(7.3204, abs=1e-4)
        assert 0 <= ev("math.random") < 1
    finally:
        FUNCTION_CONTEXT.reset(token)
    assert 0 <= ev("math.random", 1) < 1  # outside an agent's step: a shared generator


def test_system_time_is_milliseconds_on_the_agents_clock():
    token = FUNCTION_CONTEXT.set(ctx(clock=VirtualClock(start=12.5)))
    try:
        assert ev("system.time") == 12500
    finally:
        FUNCTION_CONTEXT.reset(token)
    assert ev("system.time") > 1.7e12
