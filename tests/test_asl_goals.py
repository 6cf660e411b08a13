"""Jason's goals and intentions as the agent sees them: states, meta events, the terms of intentions.

Each test runs a small ``.asl`` program of our own on a virtual clock and checks
what it prints, as Jason 3.3's ``TransitionSystem``, ``Intention`` and the
internal actions of ``jason/stdlib`` (``.suspend``, ``.resume``, ``.desire``,
``.intend``, ``.succeed_goal``, ``.fail_goal``, ``.intention``) define it.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from profeta_lang.asl import load_system
from profeta_lang.engine.asl.intentions import Intention


@pytest.fixture(autouse=True)
def _fresh_intention_ids(monkeypatch):
    """Intention ids count from 1 in each test (Jason's, like ours, count over the whole process)."""
    monkeypatch.setattr(Intention, "_ids", itertools.count(1))


def _run(tmp_path: Path, text: str, **run) -> list[str]:
    (tmp_path / "a.asl").write_text(text, encoding="utf-8")
    lines: list[str] = []
    system, diagnostics = load_system([(None, str(tmp_path / "a.asl"))], virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run(**run)
    return lines


def test_an_intention_as_a_term_evaluates_no_function_inside_a_plan_it_holds(tmp_path):
    # Jason's Unifier.getAsTerm clones the values: the math.random in the plan
    # term bound to L does not draw, so the draw after .intention is the seed's first.
    out = _run(tmp_path, """
        !t.
        +!t <- .relevant_plans({+!u}, L); .set_random_seed(20); .intention(_, _, _, current);
               X = math.random(10); .print(X).
        +!u <- Y = math.random.
    """)
    assert out == ["[a] 7.320427537419555"]


def test_r33_fail_goal_on_a_goal_still_an_event_makes_it_a_deletion_event(tmp_path):
    # Jason's fail_goal.dropInEvent: +!go's event becomes -!go (no longer a desire), go's state is failed;
    # the -!go plan's end is go's achieved and finished. Goal states keep their order in the queue.
    out = _run(tmp_path, """
        !start.
        +!go(X, Y) <- .print(go_started); .wait(10).
        -!go(X, Y) <- .print(go_failed); .wait(10).
        ^!go(X, Y)[state(S)] <- .print(state(S)).
        @[atomic] +!start <- !!go(1, 3);
           if (.desire(go(1, 3))) { .print(d1) } else { .print(nod1) };
           .fail_goal(go(1, 3));
           if (.desire(go(1, 3))) { .print(d2) } else { .print(nod2) };
           .print(done).
    """)
    assert out == ["[a] d1", "[a] nod2", "[a] done", "[a] state(pending)", "[a] state(failed)", "[a] go_failed",
                   "[a] state(achieved)", "[a] state(finished)"]


def test_r33_a_failure_gives_the_failed_goal_its_reason_and_has_failure_plan(tmp_path):
    # Jason's generateGoalDeletion: the top goal (sub) failed[reason(ia_failed)], then executing[reason(
    # has_failure_plan)]; the -!go plan's end is go's achieved; an initial goal is pending first.
    out = _run(tmp_path, """
        !start.
        +!start <- !go(1); .print(after).
        +!go(X) <- !sub(X).
        +!sub(X) <- .fail.
        -!go(X) <- .print(go_failed).
        ^!go(X)[state(S)[reason(R)]] <- .print(go(S, R)).
        ^!sub(X)[state(S)[reason(R)]] <- .print(sub(S, R)).
        ^!start[state(S)[reason(R)]] <- .print(start(S, R)).
    """)
    states = [line for line in out if "(" in line]
    assert states == ['[a] start(pending,"")', '[a] start(executing,"")', '[a] go(pending,"")', '[a] go(executing,"")',
                      '[a] sub(pending,"")', '[a] sub(executing,"")', "[a] sub(failed,ia_failed)",
                      "[a] sub(executing,has_failure_plan)", '[a] go(achieved,"")', '[a] go(finished,"")',
                      '[a] start(achieved,"")', '[a] start(finished,"")']


def test_a_failure_without_a_failure_plan_finishes_every_goal_of_the_intention(tmp_path):
    out = _run(tmp_path, """
        !start.
        +!start <- !go.
        +!go <- .fail.
        ^!G[state(S)[reason(R)]] : S \\== pending & S \\== executing <- .print(G, " ", S, " ", R).
    """)
    assert [line for line in out if line.startswith(("[a] go ", "[a] start "))] == [
        "[a] go failed ia_failed", "[a] go finished ", "[a] start failed ", "[a] start finished "]


def test_r33_succeed_goal_on_a_goal_still_an_event_removes_it_as_achieved(tmp_path):
    out = _run(tmp_path, """
        !start.
        +!go(X, Y) <- .print(go_started); .wait(200).
        ^!go(X, Y)[state(S)[reason(R)]] <- .print(state(S, R)).
        +!start <- !!go(1, 3); .succeed_goal(go(1, 3)); .wait(100);
           if (.desire(go(1, 3))) { .print(d2) } else { .print(nod2) }.
    """)
    assert out == ['[a] state(pending,"")', '[a] state(achieved,"")', '[a] state(finished,"")', "[a] nod2"]


def test_succeed_goal_ends_the_means_above_the_goal_and_the_intention_goes_on_after_it(tmp_path):
    # Jason 3.3 prints just this: only the goal named is achieved (not sub above it); top goes on after !go;
    # an intention's own goal ends there, the plan that called .succeed_goal with it.
    out = _run(tmp_path, """
        !start. !other. !g3.
        +!go(X) <- !sub(X); .print(go_after_sub).
        +!sub(X) <- .wait(200); .print(sub_end).
        +!top <- !go(1); .print(top_after_go).
        ^!G[state(achieved)] <- .print(G, " achieved").
        +!start <- !top.
        +!other <- .wait(50); .succeed_goal(go(_)); .print(other_end).
        +!g3 <- !self; .print(g3_after_self).
        +!self <- !s2; .print(self_after_s2).
        +!s2 <- .succeed_goal(self); .print(not_here).
    """)
    assert out == ["[a] g3_after_self", "[a] self achieved", "[a] g3 achieved", "[a] top_after_go", "[a] other_end",
                   "[a] go(1) achieved", "[a] top achieved", "[a] start achieved", "[a] other achieved"]


def test_r33_suspend_takes_a_goal_still_an_event_out_of_the_queue_until_resume(tmp_path):
    # Jason 3.3 prints just this: a suspended event is still a desire, not an intention; resumed, it is queued
    # again (pending); .intention says the stepping one is running, a .wait's one waiting[reason(wait(Id)[time(Ms)])].
    out = _run(tmp_path, """
        !start.
        +!go(X, Y) <- .print(go_started); .wait(300); .print(go_end).
        ^!go(X, Y)[state(S)[reason(R)]] <- .print(state(S, R)).
        @[atomic] +!start <- !!go(1, 3);
           .suspend(go(1, 3));
           if (.desire(go(1, 3))) { .print(d2) } else { .print(nod2) };
           if (.intend(go(1, 3))) { .print(i2) } else { .print(noi2) };
           !!later.
        +!later <- .wait(50);
           .resume(go(1, 3)); .wait(10);
           if (.intend(go(1, 3))) { .print(i4) } else { .print(noi4) };
           .findall(p(I, S), .intention(I, S), L2); .print(L2).
    """)
    assert out == ["[a] d2", "[a] noi2", '[a] state(pending,"")', "[a] state(suspended,suspend_ia)",
                   "[a] state(resumed,resume_ia)", '[a] state(pending,"")', "[a] go_started", '[a] state(executing,"")',
                   "[a] state(waiting,wait(7)[time(300)])", "[a] i4",
                   "[a] [p(4,running),p(7,waiting[reason(wait(7)[time(300)])])]", "[a] go_end",
                   '[a] state(executing,"")', '[a] state(achieved,"")', '[a] state(finished,"")']


def test_r33_a_suspended_intention_whose_wait_ends_waits_for_resume_alone(tmp_path):
    # Jason 3.3 prints just this: suspended in its .wait(100), w is not intended but still desired; its wait
    # over, it is suspended[reason(suspended-1)] until .resume(w), then executing again.
    out = _run(tmp_path, """
        !w. !ctl.
        +!w <- .wait(100); .print(w2).
        ^!w[state(S)[reason(R)]] : S \\== pending <- .print(S, " ", R).
        +!ctl <- .wait(10); .suspend(w); .findall(p(I, S), .intention(I, S), L); .print(L);
           if (.intend(w)) { .print(iw) } else { .print(noiw) };
           if (.desire(w)) { .print(dw) } else { .print(nodw) };
           .wait(200); .print(after_wait); .resume(w); .print(resumed).
    """)
    assert out == ["[a] executing ", "[a] waiting wait(1)[time(100)]", "[a] suspended suspend_ia",
                   "[a] [p(4,running),p(1,suspended),p(5,running)]", "[a] noiw", "[a] dw", "[a] suspended suspended-1",
                   "[a] after_wait", "[a] w2", "[a] resumed", "[a] resumed resume_ia", "[a] executing ", "[a] achieved ",
                   "[a] finished "]


def test_what_a_variable_takes_of_a_plans_body_prints_as_steps_without_braces(tmp_path):
    # Jason 3.3 prints just this; so .substring(".print(", B, 0) holds for a plan's body B.
    out = _run(tmp_path, """
        !t.
        +!t <- X = { .print(a); .print(b); .print(c) }; X = { A; R }; .print(A, "|", R);
           Y = {+!g <- .print(a); .print(b)}; Y = {+!T <- B}; .print(B);
           if (.substring(".print(", B, 0)) { .print(ok) };
           Z = {+!g <- .print(a); .print(b)}; Z = {+!T2 <- B1; B2}; .print(B1, "|", B2).
    """)
    assert out == ["[a] .print(a)|{ .print(b); .print(c) }", "[a] .print(a); .print(b)", "[a] ok", "[a] .print(a)|.print(b)"]


def test_list_plans_prints_each_plan_of_the_library_ending_with_a_dot(tmp_path):
    out = _run(tmp_path, """
        !t.
        +!t <- .list_plans({+!g(_)}).
        +!g(X) <- .print(X).
    """)
    assert out == ['[a] @p__2[source(self),url("file:' + str(tmp_path / "a.asl") + '")] +!g(X) <- .print(X).']
