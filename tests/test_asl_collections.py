"""Jason's sets, queues and maps (``.set.*``, ``.queue.*``, ``.map.*``; profeta_lang.engine.asl.stdlib.collections).

Small programs of our own, each run on the Jason agent; the lines they print
are those Jason 3.3 prints for the same programs (run with its jar): the
order a set keeps, the heap a priority queue keeps, how each prints, and the
error a wrong argument fails a plan with.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from profeta_lang.asl import load_system
from profeta_lang.cli import main
from profeta_lang.engine.asl.stdlib import REGISTRY, sort_key
from profeta_lang.engine.asl.stdlib.collections import AslMap, AslQueue, AslSet
from profeta_lang.engine.asl.terms import Struct, Var, atom


def _run(tmp_path: Path, text: str, name: str = "a") -> list[str]:
    path = tmp_path / f"{name}.asl"
    path.write_text(text, encoding="utf-8")
    lines: list[str] = []
    system, diagnostics = load_system([(None, str(path))], virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run()
    return [line.removeprefix(f"[{name}] ") for line in lines]


SET_ORDER = """
!go.
+!go <-
  .set.create(S);
  .set.add(S, g(1)); .set.add(S, k); .set.add(S, 7); .set.add(S, "y"); .set.add(S, [2]);
  .set.add(S, ~k); .set.add(S, k[n]); .set.add(S, 2.0); .set.add(S, 2); .set.add(S, k); .set.add(S, "y z");
  .print(S);
  .length(S, N); .print(N);
  .set.to_list(S, L); .print(L).
"""


def test_a_set_holds_each_term_once_in_jasons_order_and_prints_in_braces(tmp_path):
    assert _run(tmp_path, SET_ORDER) == [
        '{2,7,"y z","y",[2],g(1),k,k[n],~k}',  # strings by their quoted texts: ' ' is before '"'
        "9",
        '[2,7,"y z","y",[2],g(1),k,k[n],~k]',
    ]


SET_OPS = """
!go.
+!go <-
  .set.add_all(A, [p, q, r, q]); .print(A);
  .set.union(A, [s, o]); .print(A);
  .set.intersection(A, [o, q, x]); .print(A);
  .set.create(B); .set.add_all(B, [m, n]); .set.add_all(A, B); .print(A);
  .set.difference(A, [o, n]); .print(A);
  .set.remove(A, q); .print(A);
  .set.copy(A, C); .set.add(C, z); .print(A, " ", C);
  .set.clear(A); .print(A, " ", C);
  .set.to_list(D, DL); .print(D, DL).
"""


def test_the_set_actions_change_the_set_in_place_and_copy_makes_another(tmp_path):
    assert _run(tmp_path, SET_OPS) == [
        "{p,q,r}", "{o,p,q,r,s}", "{o,q}", "{m,n,o,q}", "{m,q}", "{m}", "{m} {m,z}", "{} {m,z}",
        "{}[]",  # a free first argument is a new set, as Jason's getSet makes
    ]


SET_USES = """
!go.
+!go <-
  .set.add_all(S, [c, c[x], b, f(1), f(2)]);
  for (.member(X, S)) { .print("item ", X); }
  .findall(Y, .member(f(Y), S), Ys); .print(Ys);
  if (.member(c, S)) { .print("c in") }
  .set.remove(S, c);
  if (not .member(c, S)) { .print("c out, though c[x] is in") }
  .findall(T, .type(S, T), Ts); .print(Ts);
  .set.create(E); if (.empty(E)) { .print("empty") }
  .set.add_all(S2, [f(2), f(1), c[x], b]);
  if (S == S2) { .print("equal") }
  if (S = S2) { .print("unify") }
  +keep(S2); .set.add(S2, later); ?keep(K); .print(K);
  .print(w(S2, [S2])).
"""


def test_member_length_type_and_for_take_a_set_which_is_shared_and_equal_by_content(tmp_path):
    assert _run(tmp_path, SET_USES) == [
        "item b", "item c", "item c[x]", "item f(1)", "item f(2)",
        "[1,2]",
        "c in",
        "c out, though c[x] is in",  # a ground term is looked up, not unified
        "[set,ground]",
        "empty",
        "equal", "unify",
        "{b,c[x],f(1),f(2),later}",  # the belief holds the very set
        "w({b,c[x],f(1),f(2),later},[{b,c[x],f(1),f(2),later}])",
    ]


QUEUE = """
!go.
+!go <-
  .queue.create(Q);
  .queue.add(Q, m); .queue.add(Q, d); .queue.add_all(Q, ["t", 4, d]);
  .print(Q); .length(Q, N); .print(N);
  .queue.head(Q, H); .print(H, " ", Q);
  .queue.remove(Q, R); .print(R, " ", Q);
  .queue.to_list(Q, L); .print(L);
  .findall(X, .member(X, Q), Xs); .print(Xs);
  .queue.copy(Q, C); .queue.add(C, z); .queue.clear(Q); .print(Q, " ", C);
  .findall(T, .type(C, T), Ts); .print(Ts);
  .queue.create(Q2);
  if (Q2 \\== Q) { .print("two queues differ") }
  if (C == C) { .print("a queue is itself") }.
"""


def test_a_queue_hands_out_first_in_first_out_and_prints_as_java(tmp_path):
    assert _run(tmp_path, QUEUE) == [
        '[m, d, "t", 4, d]', "5",
        'm [m, d, "t", 4, d]',
        'm [d, "t", 4, d]',
        '[d,"t",4,d]',
        '[d,"t",4,d]',
        '[] [d, "t", 4, d, z]',
        "[queue,ground]",
        "two queues differ",
        "a queue is itself",
    ]


PRIORITY = """
!go.
+!go <-
  .queue.create(P, priority);
  .queue.add_all(P, [6, 4, 9, 2, 10, 3, 8, 4, t(3,b), t(3,a), t(2,z), "w", [y]]);
  .print(P);
  .queue.copy(P, P2); .print(P2);
  .queue.remove(P, A); .queue.remove(P, B); .print(A, " ", B, " ", P);
  .queue.add(P, 1); .print(P);
  .queue.to_list(P, L); .print(L);
  .queue.create(F, "priority"); .queue.add_all(F, [3, 1]); .print(F).
"""


def test_a_priority_queue_keeps_javas_heap_and_gives_the_least_term_first(tmp_path):
    assert _run(tmp_path, PRIORITY) == [
        '[2, 4, 3, 4, 10, 9, 8, 6, t(3,b), t(3,a), t(2,z), "w", [y]]',
        '[2, 4, 3, 4, 10, 9, 8, 6, t(3,b), t(3,a), t(2,z), "w", [y]]',
        '2 3 [4, 4, 8, 6, 10, 9, [y], "w", t(3,b), t(3,a), t(2,z)]',
        '[1, 4, 4, 6, 10, 8, [y], "w", t(3,b), t(3,a), t(2,z), 9]',
        '[1,4,4,6,10,8,[y],"w",t(3,b),t(3,a),t(2,z),9]',
        "[3, 1]",  # only the atom priority makes a priority queue
    ]


def test_a_priority_queue_polls_its_terms_in_the_standard_order():
    rng = random.Random(7)
    terms = [rng.choice([rng.randint(0, 20), atom(rng.choice("abc")), Struct("f", (rng.randint(0, 5),)),
                         (rng.randint(0, 3),), str(rng.randint(0, 9))]) for _ in range(200)]
    q = AslQueue(priority=True)
    for t in terms:
        q.offer(t)
    polled = [q.poll() for _ in terms]
    assert [sort_key(t) for t in polled] == sorted(sort_key(t) for t in terms)
    assert q.poll() is None and len(q) == 0


MAP = """
!go.
+!go <-
  .map.create(M);
  .map.put(M, d, 4); .map.put(M, c, "three"); .map.put(M, "s", [1]); .map.put(M, h(y), u); .map.put(M, 5, five);
  .print(M); .length(M, N); .print(N);
  .map.get(M, c, C); .print(C);
  .map.get(M, nokey, V, fallback); .print(V);
  .map.put(M, d, 44); .print(M);
  for (.map.key(M, K)) { .print("key ", K); }
  .findall(Vv, .map.value(M, Vv), Vs); .print(Vs);
  .findall(Y, .map.key(M, h(Y)), Ys); .print(Ys);
  .map.remove(M, d, Rd); .print(Rd, " ", M);
  .map.copy(M, M2); .map.clear(M); .print(M, " ", M2);
  .findall(T, .type(M2, T), Ts); .print(Ts);
  .map.create(M3); .map.create(M4);
  if (M3 == M4) { .print("equal") } else { .print("two maps are never equal") }
  .map.put(M5, k, v); .print(M5).
"""


def test_a_map_keeps_its_keys_in_order_and_prints_key_arrow_value(tmp_path):
    assert _run(tmp_path, MAP) == [
        '{5->five,"s"->[1],c->"three",d->4,h(y)->u}', "5",
        "three",
        "fallback",
        '{5->five,"s"->[1],c->"three",d->44,h(y)->u}',
        "key 5", "key s", "key c", "key d", "key h(y)",
        '[five,[1],"three",44,u]',
        "[y]",
        '44 {5->five,"s"->[1],c->"three",h(y)->u}',
        '{} {5->five,"s"->[1],c->"three",h(y)->u}',
        "[map,ground]",
        "two maps are never equal",  # MapTermImpl.equals asks for a set
        "{k->v}",
    ]


@pytest.mark.parametrize("body, error", [
    (".set.create(S); .set.create(S)", "ia_failed"),  # create wants a free variable
    (".set.add(nope, a)", "unknown"),  # Jason: a NullPointerException
    (".set.create(S); .set.add(S)", "unknown"),  # Jason: an index out of bounds
    (".set.create(S); .set.add_all(S, nolist)", "unknown"),  # Jason: a ClassCastException
    (".set.create(S); .set.union(S, 3)", "unknown"),
    (".queue.create(Q); .queue.head(Q, X)", "ia_failed"),  # an empty queue
    (".queue.create(Q); .queue.remove(Q, X)", "ia_failed"),
    (".queue.add(Q, a)", "unknown"),  # no queue: nothing makes one here
    (".set.create(S); .queue.add(S, a)", "unknown"),
    (".queue.create(Q); .set.create(S); .queue.add_all(Q, S)", "unknown"),  # a set is no list
    (".map.create(M); .map.get(M, k, V)", "ia_failed"),  # a missing key, no default
    (".map.create(M); .map.remove(M, k, V)", "ia_failed"),
    (".map.put(7, k, v)", "unknown"),
    (".map.create(M); .member(X, M)", "wrong_arguments"),  # .member takes no map
])
def test_a_wrong_argument_fails_the_plan_with_jasons_error(tmp_path, body, error):
    out = _run(tmp_path, f"!go.\n+!go <- {body}; .print(not_here).\n"
                         "-!go[error(E), code_line(L)] <- .print(E, \" at line \", L).\n")
    assert out == [f"{error} at line 2"]


def test_a_wrong_argument_without_a_failure_plan_is_said_without_a_traceback(tmp_path, capsys):
    (tmp_path / "a.asl").write_text("!go.\n+!go <- .set.add(1, a).\n!after.\n+!after <- .print(still_here).\n",
                                    encoding="utf-8")
    assert main(["run", str(tmp_path / "a.asl"), "--virtual-time"]) == 0
    captured = capsys.readouterr()
    assert "[a] still_here" in captured.out and "Traceback" not in captured.out + captured.err
    assert ".set.add: 1 is not a set" in captured.out


SEARCH = """
{ register_function("cost.left", 1, "left") }
edge(s, a, 4). edge(s, b, 1). edge(b, a, 1). edge(a, t, 1). edge(b, t, 5).
left(t, 0). left(N, 1) :- N \\== t.

path(From, To, Path, Cost) :-
  .queue.create(Open, priority) & .set.create(Seen) &
  .queue.add(Open, n(0, 0, [From])) & step(Open, Seen, To, n(_, Cost, Back)) & .reverse(Back, Path).
step(Open, Seen, To, n(F, G, [To|P])) :- .queue.head(Open, n(F, G, [To|P])).
step(Open, Seen, To, Found) :-
  .queue.remove(Open, n(_, G, [N|P])) & N \\== To & .set.add(Seen, N) &
  .findall(n(F2, G2, [M, N|P]), edge(N, M, C) & not .member(M, Seen) & G2 = G + C & F2 = G2 + cost.left(M), Next) &
  .queue.add_all(Open, Next) & step(Open, Seen, To, Found).

!go.
+!go <- ?path(s, t, P, C); .print(P, " costs ", C); X = cost.left(a) * 10; .print(X).
"""


def test_a_search_in_rules_over_a_priority_queue_and_a_set_with_a_rule_function(tmp_path):
    assert _run(tmp_path, SEARCH) == ["[s,b,a,t] costs 3", "10"]


def test_profeta_check_knows_the_collection_actions_and_looks_into_rules(tmp_path, capsys):
    path = tmp_path / "k.asl"
    path.write_text("r(S) :- .set.ad(S, 1).\n!go.\n+!go <- .set.add(S, 1); .map.put(M, k, S); .queue.creat(Q); "
                    ".print(M, Q).\n", encoding="utf-8")
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert f"{path}:1:1: error: unknown internal action .set.ad" in out and "did you mean `.set.add`?" in out
    assert f"{path}:3:" in out and "did you mean `.queue.create`?" in out
    assert out.index(".set.ad") < out.index(".queue.creat")  # in the order of the source
    assert "2 errors" in out
    assert {".set.union", ".queue.to_list", ".map.value"} <= set(REGISTRY)


def test_the_terms_print_order_and_compare_as_jasons():
    s1, s2 = AslSet([atom("b"), 1]), AslSet([1, atom("b"), 1.0])
    assert str(s1) == "{1,b}" and s1 == s2 and len(s2) == 2
    m = AslMap()
    m.put(atom("k"), "v")
    same = m
    assert str(m) == '{k->"v"}' and m == same and m != AslMap()
    # after numbers, strings, lists and structures; before variables
    ordered = sorted([Var("X"), s1, Struct("z", (1,)), (1,), "s", 3], key=sort_key)
    assert ordered == [3, "s", (1,), Struct("z", (1,)), s1, ordered[-1]] and type(ordered[-1]) is Var
