"""The Jason agent's fast paths do what the general ones do: rounds that skip idle agents, compiled plans.

Each test runs one program of our own twice, the fast way and the general
way (every agent every round; every plan through the general solver), and
checks that the agents print the very same lines in the same order.
"""

from __future__ import annotations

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
