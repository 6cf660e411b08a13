"""The Jason agent's fast paths do what the general ones do: rounds that skip idle agents, compiled plans.

Each test runs one program of our own twice, the fast way and the general
way (every agent every round; every plan through the general solver), and
checks that the agents print the very same lines in the same order.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

from profeta_lang.asl import load_system
from profeta_lang.engine.asl import schedule


def _run(tmp_path: Path, files: dict[str, str], **run) -> list[str]:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lines: list[str] = []
    first = next(iter(files))
    specs = [(None, str(tmp_path / first))] if first.endswith(".mas2j") else [
        (None, str(tmp_path / name)) for name in files if name.endswith(".asl")]
    system, diagnostics = load_system(specs, virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run(**run)
    return lines


_RING = {
    "ring.mas2j": "MAS ring { agents: a ring.asl #4; }",
    "ring.asl": """
        !start.
        +!start : .my_name(Me) & Me == a1 <- .print(go); .send(a3, tell, hop(1)); .send(a2, tell, hop(1));
                                             .print(sent); .print(on); .wait(10); .print(later).
        +!start.
        +hop(N) : N < 6 & .my_name(Me) <- .print(Me, " ", N); .send(a4, tell, hop(N + 1)); .print(Me, " sent");
                                          .send(a1, tell, hop(N + 1)); .print(Me, " sent again").
        +hop(N) <- .print(done, N).
    """,
}


def test_rounds_that_skip_idle_agents_run_cycles_in_the_order_of_rounds_over_all(tmp_path, monkeypatch):
    fast = _run(tmp_path, _RING)
    # The general way: every agent may work, so each takes every round (as before idle agents were skipped).
    monkeypatch.setattr(schedule, "may_work", lambda agent: not agent.stopped)
    general = _run(tmp_path, _RING, max_cycles=2000)
    assert fast == general
    assert len(fast) > 10 and fast[0] == "[a1] go"


def test_a_function_in_a_round_draws_from_the_agent_whose_turn_it_is(tmp_path):
    # (schedule.Rounds.turn: the round's function context, set once a round, says whose turn it is)
    files = {"r.mas2j": "MAS r {\n agents: r r.asl #3;\n}\n", "r.asl": """
        !go(3).
        +!go(0).
        +!go(N) <- X = math.random(100); .my_name(M); .print(M, " ", X); !go(N - 1).
    """}
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lines: list[str] = []
    system, _ = load_system([(None, str(tmp_path / "r.mas2j"))], virtual=True, seed=42, out=lines.append)
    system.run()
    draws = {}
    for line in lines:
        name, value = line.split()[1:]
        draws.setdefault(name, []).append(value)
    # each agent's own generator, made for the one seed: the three draw the same numbers, in their turns
    assert len(lines) == 9 and draws["r1"] == draws["r2"] == draws["r3"] and len(set(draws["r1"])) == 3
    assert [line.split()[0] for line in lines[:3]] == ["[r1]", "[r2]", "[r3]"]


_PLANS = {"p.asl": """
    b(1). b(2). b(3). c(2, x). c(3, y). d("s"). ~n(1).
    big(X) :- b(X) & X > 1.
    !run.
    +!run <- !g(1); !g(2); !g(3); !h(2, 2); !h(2, 3); !k(f(1)); !m; +w(0); !loop; -+b(9); !show.
    +!g(X) : b(Y) & Y > X & c(Y, Z) & not Z == y <- .print(g, X, Y, Z).
    +!g(X) : big(Y) & Y \\== X | d(Y) <- .print(g_or, X, Y).
    +!g(X) : .member(Y, [a, b]) & Y == b & ~n(1) <- .print(g_ia, X, Y).
    +!h(X, X) <- .print(same, X).
    +!h(X, Y) : X < Y & b(_) <- .print(less, X, Y).
    +!k(f(A)) : b(A)[source(S)] <- .print(k, A, S).
    +!m : b(X) & X >= 3 & X <= 3 & "a" < "b" <- N = X * 2; if (N > 5 & b(3)) { .print(if, N) } else { .print(else) }.
    +!loop : w(I) & I < 3 <- -+w(I + 1); !loop.
    +!loop <- while (w(I) & I > 0) { -w(I); +w(I - 1); .print(w, I) }.
    +!show <- .findall(X, b(X), L); .print(L).
    +!X[source(self)] : X = zz <- .print(never).
"""}


def test_compiled_plans_choose_and_bind_as_the_general_solver_does(tmp_path, monkeypatch):
    from profeta_lang.engine.asl import compiled

    fast = _run(tmp_path, _PLANS)
    monkeypatch.setattr(compiled, "ENABLED", False)
    general = _run(tmp_path, _PLANS)
    assert fast == general
    assert "[p] g1x" not in fast and "[p] [9,2,3]" in fast and "[p] same2" in fast


_ALONE = {
    "alone.mas2j": "MAS alone { agents: a alone.asl #3; }",
    "alone.asl": """
        n(0).
        !start.
        +!start : .my_name(a2) <- !count.
        +!start.
        +!count : n(N) & N < 30 <- M = N + 1; -+n(M); if (M == 10) { .send(a3, tell, hi(M)); .send(a1, tell, hi(M)) };
                                   if (M == 20) { .at("now +5 ms", {+!late}) }; !count.
        +!count : n(N) <- .print(counted, N).
        +!late <- .print(late).
        +hi(M)[source(S)] <- .print(hi, M, S); .send(S, tell, back(M)).
        +back(M)[source(S)] <- .print(back, M, S).
    """,
}


def test_one_agent_at_work_runs_its_rounds_back_to_back_as_rounds_would(tmp_path, monkeypatch):
    # One agent counts alone; midway it pokes an agent after it and one before it, and sets a timer.
    fast = _run(tmp_path, _ALONE)
    monkeypatch.setattr(schedule.Rounds, "alone", lambda self: None)  # the general way: a round at a time
    general = _run(tmp_path, _ALONE)
    assert fast == general
    assert "[a2] counted30" in fast and "[a3] hi10a2" in fast and "[a2] late" in fast


_REPLACE = {"r.asl": """
    b(1)[source(a)]. b(2)[source(self), source(a)]. b(3). c(1)[source(a)].
    !run.
    +!run <- -+b(7); .findall(X[A], b(X)[A], L); .print(L); -+b(8); .findall(X, b(X), L2); .print(L2);
             -+c(5); .findall(Y[A], c(Y)[A], L3); .print(L3); -+d(1); -+d(2); .findall(Z, d(Z), L4); .print(L4).
    -b(X)[source(self)] <- .print(gone, X).
"""}


def test_replace_removes_the_belief_the_general_removal_would(tmp_path, monkeypatch):
    from profeta_lang.engine.asl.bb import BeliefBase
    from profeta_lang.engine.asl.intentions import SRC_SELF
    from profeta_lang.engine.asl.terms import Struct, annot_list

    fast = _run(tmp_path, _REPLACE)

    def general(bb, key, src):  # the first belief of the key that has src, through remove() alone
        for bel in bb.candidates(key):
            if src in annot_list(bel.annots):
                removed = bb.remove(Struct(bel.functor, bel.args, (SRC_SELF,), bel.neg))
                if removed is not None:
                    return removed
        return None

    monkeypatch.setattr(BeliefBase, "remove_source_first", general)
    assert _run(tmp_path, _REPLACE) == fast
    assert len(fast) >= 5 and any("gone" in line for line in fast)


_BODY = {"b.asl": """
    n(0). s("x"). f(1.5). e(7)[source(a)]. e(8)[source(a)].
    !run.
    +!run <- !count(0); X = 2; X = 1 + 1; Y = X * 2.5; Z = Y - X; .print(Z); T = f(1); U = T + 1; .print(U);
             !g(1, "a", 2.5); !g(f(X), b, Y); -+s("y"); -+s(f(2)); .findall(S, s(S), L); .print(L);
             -+f(Z); -+f(Z); ?f(F); .print(F); !h(3); .print(after_h); !w(0); if (true) { K = Z + 1; -+k(K); !g(K, K, K) };
             !bad(2); !e(3); !!late(1); .print(now).
    +!e(N) <- for (.range(I, 1, N)) { +e(I); +e(I * 2); ++q(I + 1); +<e(0 - I) }; .findall(E, e(E), L); .print(L);
              -e(2); -e(N + 10); --q(2); -e(I); .findall(Q, q(Q), L2); .print(L2); +e("s"); +e(f(N)); -e(f(3)); -e("s");
              .findall(E, e(E), L3); .print(L3); !g(N - 1, N + 0.5, "t");
              +e(7); -e(7); -e(8); .findall(A, e(7)[A], L4); .findall(A, e(8)[A], L5); .print(L4, L5).
    +e(I) : I > 5 <- .print(plus_e, I).
    -e(I) <- .print(minus_e, I).
    +q(I) <- .print(plus_q, I).
    -q(I) <- .print(minus_q, I).
    +!late(N) <- .print(late, N).
    +!count(N) : N < 5 <- M = N + 1; -+n(M); !count(M).
    +!count(N) <- .print(counted, N).
    +!g(A, B, C) <- .print(g, A, B, C).
    +!h(N) : N > 0 <- M = N - 1; .print(h, M); !h(M).
    +!h(_).
    +!w(I) : I < 3 <- J = I + 1; -+n(J); while (n(V) & V < 3) { V2 = V + 1; -+n(V2); .print(while, V2) };
                       !w(J).
    +!w(I) <- .print(w, I).
    +n(M) : M == 3 <- .print(plus_n, M).
    -n(M)[source(self)] : M == 4 <- .print(minus_n, M).
    +!bad(N) <- M = N + 1; M = N * 2; .print(never, M).
    -!bad(N)[error(E), code(C)] <- .print(failed, N, E, C).
"""}


def test_compiled_body_steps_bind_add_and_post_as_the_general_steps_do(tmp_path, monkeypatch):
    # X = A op B, -+b(...), !g(...): each with numbers, strings, a bound X, a structure, plans that react, a failure.
    from profeta_lang.engine.asl import compiled

    fast = _run(tmp_path, _BODY)
    monkeypatch.setattr(compiled, "ENABLED", False)
    general = _run(tmp_path, _BODY)
    assert fast == general
    assert "[b] counted5" in fast and "[b] plus_n3" in fast and "[b] minus_n4" in fast and "[b] g444" in fast
    assert any(line.startswith("[b] failed2") for line in fast) and "[b] plus_e6" in fast and "[b] minus_q2" in fast
    assert "[b] g23.5t" in fast and "[b] [source(a)][source(a)]" in fast


_SHARED = {
    "s.mas2j": "MAS s { agents: a s.asl #3; }",
    "s.asl": """
        n(0).
        !start.
        +!start : .my_name(Me) <- !count(Me); .add_plan({@extra[atomic] +!more(X) : n(N) <- -+n(N + X); .print(more, N)});
                                  !more(10); !more(1); .print(end, Me).
        +!count(Me) : n(N) & N < 3 <- M = N + 1; -+n(M); .print(Me, M); !count(Me).
        +!count(Me) <- .send(a1, tell, done(Me)).
        +done(A) : .count(done(_), 3) <- .print(all, A).
    """,
}


def test_agents_of_one_program_share_its_plans_closures_and_act_as_the_general_way(tmp_path, monkeypatch):
    from profeta_lang.engine.asl import compiled

    fast = _run(tmp_path, _SHARED)
    monkeypatch.setattr(compiled, "ENABLED", False)
    general = _run(tmp_path, _SHARED)
    assert fast == general
    assert "[a3] a33" in fast and "[a2] more13" in fast and "[a1] enda1" in fast


_CONTEXTS = {"c.asl": """
    b(1). b(2). b(3). c(1, 0). c(2, 5). c(3, 9). c(3, 2). d(x). d("s"). n(0). f(2.5). g(f(1)). h(X).
    big(X) :- b(X) & X > 2.
    !run. !side.
    +!run <- !t(1); !t(6); !t(20); !u(2); !u(3); !v; !w(x); !w("s"); !w(y); !cnt; !r; !nope(1); !s(3); !k(f(1));
             !o(b); !l; !m(1); !p(3); !p(5); !q; !z(5); X = foo; !bad(X); .print(after).
    +!t(N) : b(X) & c(X, Y) & Y > N <- .print(t, N, X, Y).
    +!t(N) : N > 10 & b(X) & X > 2 & c(X, Y) & Y < 5 <- .print(t_late, N, X, Y).
    +!t(N) <- .print(t_none, N).
    +!u(N) : b(X) & X >= N & X <= N & X == N & c(X, Y) & Y \\== 9 <- .print(u, X, Y).
    +!v : big(X) & c(X, Y) <- .print(v, X, Y).
    +!w(A) : d(A) & b(1) & f(F) & F < 3 <- .print(w, A, F).
    +!w(A) <- .print(w_none, A).
    +!cnt : n(X) & X < 5 <- -+n(X + 1); !cnt.
    +!cnt : n(X) <- .print(cnt, X).
    +n(X) : X == 3 <- .print(saw, X).
    -n(X) : X == 1 <- .print(lost, X).
    +!r <- for (.range(I, 1, 3)) { -+m(I) }; ?m(M); .print(m, M).
    +!nope(X) : X > 5 <- .print(never).
    -!nope(X) <- .print(failed, X).
    +!s(N) : c(X, Y) & c(Y, Z) & Z >= N <- .print(s, X, Y, Z).
    +!k(A) : g(A) & b(1) <- .print(k, A).
    +!o(X) : h(Y) & Y == X <- .print(o, X).
    +!o(X) <- .print(o_none, X).
    +!l : b(X) & X > 1 & b(Y) & Y > X & c(Y, Z) & Z < 9 <- .print(l, X, Y, Z).
    +!m(N) : c(N, Y) & Y < N <- .print(m_first, Y).
    +!m(N) : N < 2 & c(3, Y) & Y < 5 <- .print(m, Y).
    +!p(N) : b(X) & X + 1 < N & c(X, Y) & Y * 2 >= N - 1 <- .print(p, N, X, Y).
    +!p(N) <- .print(p_none, N).
    +!q : f(F) & F * 2 > 4 & b(X) & X - 1 == 1 <- .print(q, F, X).
    +!z(N)[source(self)] : b(X) & X * 3 > N <- .print(z, N, X).
    +!bad(X) : X < 3 & b(1) <- .print(bad_never).
    +!bad(X) <- .print(bad, X).
    @a1[atomic] +!side <- .print(side1); .print(side2); !!two; .print(side3).
    +!two <- .wait(1); .print(two); Y = 1; Y = Y + 1; .print(never).
    -!two[error(E)] <- .print(two_failed, E).
"""}


def test_generated_contexts_and_the_hot_cycle_choose_and_run_as_the_general_way(tmp_path, monkeypatch):
    # Contexts of belief literals and comparisons (generated, plan_code.py) that backtrack over several beliefs
    # and levels, read bindings of the trigger, meet a rule, a structure, a variable belief, a failing
    # comparison of terms that are not numbers, sums compared (`X + 1 < N`); cycles on the hot path (hot.py) beside an [atomic] plan, a wait
    # and a failed step. Each fast path switched off in turn prints the very same lines.
    from profeta_lang.engine.asl import compiled, hot, plan_code

    def run(**off) -> list[str]:
        monkeypatch.setattr(compiled, "_SHARED", type(compiled._SHARED)())  # (no closures of an earlier run)
        for module, value in ((compiled, off.get("compiled", True)), (hot, off.get("hot", True)),
                              (plan_code, off.get("code", True))):
            monkeypatch.setattr(module, "ENABLED", value)
        return _run(tmp_path, _CONTEXTS)

    fast = run()
    assert fast == run(code=False) == run(hot=False) == run(hot=False, code=False, compiled=False)
    assert fast == run(compiled=False)
    assert fast[3:] == ["[c] t125", "[c] t639", "[c] t_late2032", "[c] u25", "[c] u32", "[c] v39", "[c] wx2.5",
                        "[c] ws2.5", "[c] w_noney", "[c] lost1", "[c] saw3", "[c] cnt5", "[c] m3", "[c] failed1",
                        "[c] s325", "[c] kf(1)", "[c] o_noneb", "[c] l232", "[c] m_first0", "[c] p_none3", "[c] p525",
                        "[c] q2.52", "[c] z52", "[c] badfoo", "[c] after",
                        "[c] two", "[c] two_failedconstraint_failed"], fast
    assert fast[:3] == ["[c] side1", "[c] side2", "[c] side3"]  # (the [atomic] plan runs alone)


def test_a_trigger_with_source_annotation_binds_as_unification_does():
    from profeta_lang.engine.asl.compiled import _matcher
    from profeta_lang.engine.asl.terms import Arith, Partial, Struct, Var
    from profeta_lang.engine.asl.unify import unify

    x, a, free = Var("X"), Var("A"), Var("F")
    trigger = Struct("g", (x,), (Struct("source", (a,)),))
    src = lambda s: Struct("source", (Struct(s),))  # noqa: E731
    events = [
        Struct("g", (5,), (src("bob"),)),
        Struct("g", (5,), (Struct("x"), src("bob"), src("ann"))),  # the first source(...) binds A
        Struct("g", (Struct("f", (1,)),), (src("self"),)),
        Struct("g", (5,), ()),  # no source: no match
        Struct("g", (5,), (Struct("x"),)),
        Struct("g", (5,), (free, src("bob"))),  # a free annotation takes source(A) first
        Struct("g", (5,), (Struct("source", (free,)),)),
        Struct("g", (5,), (Struct("source", (1, 2)), src("bob"))),
        Struct("g", (5,), (Struct("source", (Struct("bob"),), (), True), src("ann"))),  # ~source(bob) is not one
        Struct("g", (5,), Partial((src("bob"),), free)),
        Struct("g", (free,), (src("bob"),)),
        Struct("g", (Arith("+", (1, 2)),), (src("bob"),)),
        Struct("g", (5, 6), (src("bob"),)),
        Struct("h", (5,), (src("bob"),)),
        Struct("g", (5,), (src("bob"),), True),
    ]
    match = _matcher(trigger)
    assert match(events[1]) == {x: 5, a: Struct("bob")}
    assert match(events[3]) is None
    for ev in events:
        assert match(ev) == unify(trigger, ev, {}), ev
    both = Struct("g", (x,), (Struct("source", (x,)),))  # A the argument's own variable: the general way
    assert _matcher(both)(Struct("g", (Struct("bob"),), (src("bob"),))) == {x: Struct("bob")}
    assert _matcher(both)(Struct("g", (Struct("ann"),), (src("bob"),))) is None


def test_agents_of_one_program_share_its_plans_label_annotations(tmp_path):
    files = {"m.mas2j": "MAS m { agents: a p.asl #3; }",
             "p.asl": "+!g <- .print(x).\n@l[atomic] +!h <- .print(y).\n"}
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    system, diagnostics = load_system([(None, str(tmp_path / "m.mas2j"))], virtual=True, out=[].append)
    assert system is not None, [str(d) for d in diagnostics]
    agents = list(system.agents.values())
    assert [[p.label.functor for p in a.plans] for a in agents] == [["p__1", "l"], ["p__2", "l"], ["p__3", "l"]]
    assert all(a.plans[k].label.annots is agents[0].plans[k].label.annots for a in agents for k in (0, 1))
    system.label_annots = None  # an agent that makes its own: the very same labels, numbered on
    alone = system.add_agent("b", agents[0].program)
    assert [p.label.functor for p in alone.plans] == ["p__4", "l"]
    assert [p.label.annots for p in alone.plans] == [p.label.annots for p in agents[0].plans]
    assert alone.plans[1].label.annots is not agents[0].plans[1].label.annots
    assert any(getattr(a, "functor", None) == "atomic" for a in alone.plans[1].label.annots)


_INLINE = {"i.asl": """
    n(0). m(4).
    !run.
    +!run <- !cnt(0); .add_plan({@late +n(X) : X > 2 <- .print(late_n, X)}); !cnt(1); .remove_plan(late); !cnt(2);
             !dl[hard_deadline(5000)]; !f(1); !f(7); .add_plan({^!cnt(X)[state(S)] : X == 3 <- .print(state, X, S)});
             !cnt(3); ?n(N); .print(end, N); !deep(0).
    +!cnt(X) : m(M) & X < M <- -+n(X); Y = X + 1; !cnt(Y).
    +!cnt(X) <- .print(cnt, X).
    +n(X) : X == 2 <- .print(saw, X).
    +!dl <- .print(dl).
    +!f(X) : X > 5 <- .print(f, X).
    -!f(X) <- .print(failed, X).
    +!deep(X) : X < 3 <- !deep(X + 1); .print(back, X).
    +!deep(X) <- .print(bottom, X).
"""}


def test_events_taken_inside_the_lone_agent_loop_run_as_the_general_way(tmp_path, monkeypatch):
    # hot.run_cycles takes a belief event or a +!g inline (plans and closures found by hot_entry, kept until a
    # plan comes or goes): beside plans added and removed while it runs, a deadline, a failure, goal states,
    # goals that are no tail calls. Each way prints the very same lines.
    from profeta_lang.engine.asl import hot

    fast = _run(tmp_path, _INLINE)
    monkeypatch.setattr(hot, "INLINE", False)
    assert _run(tmp_path, _INLINE) == fast
    monkeypatch.setattr(hot, "ENABLED", False)
    assert _run(tmp_path, _INLINE) == fast
    assert "[i] saw2" in fast and "[i] late_n3" in fast and "[i] dl" in fast and "[i] failed1" in fast, fast
    assert "[i] f7" in fast and "[i] end3" in fast and "[i] back0" in fast and "[i] bottom3" in fast, fast
    assert fast.count("[i] late_n3") == 1 and any(line.startswith("[i] state3") for line in fast), fast


def test_what_the_hot_paths_make_without_a_constructor_has_each_of_its_slots_set(tmp_path):
    # hot.run_cycles makes an intended means, fast_steps.py an Event and a belief, as object.__new__ and one
    # assignment a slot: a slot added to any of those classes must be set there too. Each slot of those made is set.
    from profeta_lang.engine.asl.intentions import IM, Event
    from profeta_lang.engine.asl.terms import Struct, to_text

    seen: list = []
    system, _ = load_system([(None, str(_write(tmp_path)))], virtual=True, out=seen.append)
    agent = next(iter(system.agents.values())) if isinstance(system.agents, dict) else system.agents[0]
    made: list = []
    means: list = []  # (the intended means of the intention that posts an event, as it posts it)

    class Kept(deque):  # (each event queued is kept, to look at after the run)
        def append(self, ev):
            made.append(ev)
            means.extend(ev.intention.stack if ev.intention else ())
            super().append(ev)

    agent.events = Kept(agent.events)  # (before the run: the loop reads the agent's queues as it starts)
    system.run()
    assert seen == ["[w] 3"]
    assert made and all(type(ev) is Event for ev in made)
    assert len(means) > 5
    beliefs = list(agent.bb)  # (n(3), made by -+n's closure as a Struct without its constructor)
    assert [to_text(b) for b in beliefs] == ["n(3)[source(self)]"]
    for obj, cls in [(ev, Event) for ev in made] + [(im, IM) for im in means] + [(b, Struct) for b in beliefs]:
        for slot in cls.__slots__:
            getattr(obj, slot)  # (AttributeError: a slot the hot path left unset)


def _write(tmp_path: Path) -> Path:
    path = tmp_path / "w.asl"
    # (a plan for +n, which never applies: -+n posts its event, as it does not when no plan takes +n)
    path.write_text("n(0).\n!c.\n+!c : n(X) & X < 3 <- Y = X + 1; -+n(Y); !c.\n+!c : n(X) <- .print(X).\n"
                    "+n(X) : X > 9 <- .print(never).\n", encoding="utf-8")
    return path


_AT_ONCE = {
    "alone.asl": """
        n(0). k(0).
        !a.
        +!a : n(X) & X < 3 <- Y = X + 1; -+n(Y); .count(n(_), C); .print(a, Y, C); !a.
        +!a : n(3) <- !!b; -+n(4); .print(a_forks); !a.
        +!a : n(X) & X < 8 <- Y = X + 1; -+n(Y); .count(n(_), C); .print(a, Y, C); !a.
        +!a <- .print(a_done).
        +!b : k(X) & X < 4 <- Y = X + 1; !!side(Y); !!side(Y); -+k(Y); .print(b, Y);
                              if (.desire(a)) { .print(b_sees_a) } else { .print(b_no_a) }; !b.
        +!b : k(4) <- .wait(3); -+k(5); .add_plan({+n(V) <- .print(late, V)}); -+n(10); .print(b_done); !c.
        +!side(Y) <- .print(side, Y).
        -k(X) : X > 1 <- .print(minus_k, X).
        +!c <- .wait({+k(_)}, 5, E); .print(c, E); -+k(6); -+n(11); .print(c_done).
    """,
}

_AT_ONCE_MAS = {
    "m.mas2j": "MAS m { agents: p1 a.asl; p2 b.asl; }",
    "a.asl": """
        n(0).
        !go.
        +!go : n(X) & X < 10 <- Y = X + 1; -+n(Y); .print(Y); if (Y == 6) { .send(p2, tell, hi(Y)) }; !go.
        +!go <- .print(go_done).
        +back(Z) <- .print(back, Z).
    """,
    "b.asl": """
        !go.
        +!go <- .print(b_started).
        +hi(Y)[source(S)] <- .print(hi, Y, S); .send(S, tell, back(Y)).
    """,
}


def test_a_belief_event_no_plan_takes_is_taken_at_once_as_it_would_be_next_cycle(tmp_path, monkeypatch):
    # hot.AT_ONCE: -+b with no plan for +b, posted into an empty queue, ends with its intention going on at
    # once instead of an event taken next cycle. Beside other intentions, .count and .desire, .wait (for a time
    # and for an event), a plan for +b added later and messages, each agent prints the same lines in the
    # same order and runs the same number of cycles either way; the fast way made fewer events.
    from profeta_lang.engine.asl import agent as agent_module
    from profeta_lang.engine.asl import hot

    def run(files: dict, at_once: bool) -> tuple[list[str], list[int], int]:
        monkeypatch.setattr(hot, "AT_ONCE", at_once)
        posted = [0]

        class Counted(deque):
            def append(self, ev):
                posted[0] += 1
                super().append(ev)

        made = agent_module.AslAgent.__init__

        def init(self, *args, **kwargs):
            made(self, *args, **kwargs)
            self.events = Counted(self.events)

        monkeypatch.setattr(agent_module.AslAgent, "__init__", init)
        for name, text in files.items():
            (tmp_path / name).write_text(text, encoding="utf-8")
        first = next(iter(files))
        specs = [(None, str(tmp_path / first))]
        lines: list[str] = []
        system, diagnostics = load_system(specs, virtual=True, out=lines.append)
        assert system is not None, [str(d) for d in diagnostics]
        system.run()
        monkeypatch.setattr(agent_module.AslAgent, "__init__", made)
        return lines, [a.cycles for a in system.agents.values()], posted[0]

    for files in (_AT_ONCE, _AT_ONCE_MAS):
        fast, fast_cycles, fast_posted = run(files, True)
        general, general_cycles, general_posted = run(files, False)
        assert fast == general and fast_cycles == general_cycles
        assert fast_posted < general_posted, (fast_posted, general_posted)
    lines = run(_AT_ONCE, True)[0]
    assert "[alone] a81" in lines and "[alone] late10" in lines and "[alone] b_sees_a" in lines, lines
    assert "[alone] late11" in lines and "[alone] c_done" in lines, lines
    assert lines.index("[alone] a_forks") < lines.index("[alone] b1") < lines.index("[alone] a51"), lines
    mas = run(_AT_ONCE_MAS, True)[0]
    assert "[p2] hi6p1" in mas and "[p1] back6" in mas and mas.count("[p1] go_done") == 1, mas
    assert mas.index("[p1] 6") < mas.index("[p1] back6") < mas.index("[p1] go_done"), mas
