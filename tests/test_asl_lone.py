"""A lone intention's cycles run back to back (engine/asl/lone.py) do what the loop's cycles do, at every budget.

Each program runs twice, with ``lone.ENABLED`` and without, and stops after
each number of cycles in turn: the lines printed, each agent's cycle count,
belief base (in Jason's order), queued events and intentions must be the
same either way at every stop, as at the end.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import asl_states

from profeta_lang.asl import load_system
from profeta_lang.engine.asl import ahead, hot, lone

_COUNTS = """
    n(0). max(12). k(0).
    !main.
    +!main <- !count; .print(counted); !deep(0); .print(deep_done); !kloop; !mloop; !grow; .print(grown);
              !unplanned; !bad; !atomic_count; .print(end).
    +!count : n(X) & max(M) & X < M <- Y = X + 1; -+n(Y); if (Y == 5) { .send(c, tell, note(Y)) }; !count.
    +!count : n(X) <- .print(n, X).
    +note(V) <- .print(note, V).
    +!deep(N) : N < 4 <- M = N + 1; !deep(M); .print(back, N).
    +!deep(N).
    -k(X) : X > 2 <- .print(minus_k, X).
    +!kloop : k(X) & X < 5 <- Y = X + 1; -+k(Y); !kloop.
    +!kloop.
    +!mloop : n(X) & X < 16 <- -+n(X + 1); !mloop.
    +!mloop.
    +!grow : n(X) & X < 20 <- Y = X + 1; -+n(Y); if (Y == 18) { .add_plan({+n(V) <- .print(late, V)}) }; !grow.
    +!grow.
    +!unplanned : n(X) & X > 1000 <- .print(never).
    -!unplanned <- .print(recovered).
    +!bad <- Z = 1; Z = Z + 1; .print(never, Z).
    -!bad <- .print(bad_failed).
    @at[atomic] +!atomic_count : n(X) & X < 24 <- Y = X + 1; -+n(Y); !atomic_count.
    +!atomic_count <- .print(atomic_done).
"""

_RULES = """
    n(0).
    small(X) :- X < 6.
    !count.
    +!count : n(X) & small(X) <- Y = X + 1; -+n(Y); !count.
    +!count : n(X) <- .print(rules_done, X).
"""

_META = """
    n(0).
    !count.
    +!count : n(X) & X < 4 <- Y = X + 1; -+n(Y); !count.
    +!count <- .print(meta_done).
    ^!count[state(S)] : S == finished <- .print(finished).
"""

_PAIR = {
    "pair.mas2j": "MAS pair { agents: a a.asl; b b.asl; }",
    "a.asl": """
        n(0).
        !count.
        +!count : n(X) & X < 30 <- Y = X + 1; -+n(Y); if (Y == 10) { .send(b, tell, hi(Y)) }; !count.
        +!count <- .print(a_done).
        +back(Z) <- .print(back, Z).
    """,
    "b.asl": """
        +hi(Y)[source(S)] <- .print(hi, Y); .send(S, tell, back(Y)).
    """,
}


def _run(tmp_path: Path, files: dict[str, str], enabled: bool, max_cycles: int | None) -> tuple[list, list, str]:
    lone.ENABLED = enabled
    try:
        for name, text in files.items():
            (tmp_path / name).write_text(text, encoding="utf-8")
        first = next(iter(files))
        specs = [(None, str(tmp_path / first))] if first.endswith(".mas2j") else [
            (None, str(tmp_path / name)) for name in files if name.endswith(".asl")]
        lines: list[str] = []
        system, diagnostics = load_system(specs, virtual=True, out=lines.append)
        assert system is not None, [str(d) for d in diagnostics]
        why = system.run(max_cycles=max_cycles)
        return lines, asl_states(system), why
    finally:
        lone.ENABLED = True


@pytest.mark.parametrize("files", [{"c.asl": _COUNTS}, {"r.asl": _RULES}, {"m.asl": _META}, _PAIR],
                         ids=["counts", "rules", "meta", "pair"])
def test_a_lone_intentions_cycles_run_back_to_back_as_the_loop_runs_them(tmp_path, files):
    lines, state, why = _run(tmp_path, files, True, None)
    assert (lines, state, why) == _run(tmp_path, files, False, None)
    total = max(s[1] for s in state)
    for budget in range(1, total + 3):
        assert _run(tmp_path, files, True, budget) == _run(tmp_path, files, False, budget), budget
    if "c.asl" in files:
        assert lines[:3] == ["[c] note5", "[c] n12", "[c] counted"], lines
        for line in ("[c] back0", "[c] minus_k3", "[c] late19", "[c] grown", "[c] recovered", "[c] bad_failed",
                     "[c] atomic_done", "[c] end"):
            assert line in lines, (line, lines)
    if "a.asl" in files:
        assert "[b] hi10" in lines and "[a] back10" in lines and lines[-1] == "[a] a_done", lines


def test_the_lone_cycles_drop_an_intention_too_deep_as_the_loop_does(tmp_path, monkeypatch):
    monkeypatch.setattr(hot, "MAX_DEPTH", 6)
    files = {"d.asl": "!d(0).\n+!d(N) <- M = N + 1; !d(M); .print(never).\n"}
    fast = _run(tmp_path, files, True, None)
    assert fast == _run(tmp_path, files, False, None)
    assert len(fast[0]) == 1 and "plans on its stack: it is dropped" in fast[0][0], fast
    assert fast[1][0][4] == [], fast  # (no intention left)


def test_a_count_alone_runs_in_the_lone_cycles(tmp_path, monkeypatch):
    # (that the path under test is taken: the loop's own step closures run only for what lone.py hands back)
    files = {"c.asl": "n(0).\n!c.\n+!c : n(X) & X < 50 <- Y = X + 1; -+n(Y); !c.\n+!c <- .print(done).\n"}
    entered = []
    run = lone.run_lone

    def spy(agent, *args):
        before = agent.cycles
        run(agent, *args)
        entered.append(agent.cycles - before)

    monkeypatch.setattr(lone, "run_lone", spy)
    monkeypatch.setattr(ahead, "ENABLED", False)  # (its first round's cycles would be run ahead: ahead.py)
    lines = _run(tmp_path, files, True, None)[0]
    assert lines == ["[c] done"]
    assert max(entered) >= 140, entered  # (50 counts of 3 cycles: nearly all of them in one call)


def test_ctrl_c_inside_the_lone_cycles_leaves_the_intention_to_go_on_with(tmp_path):
    # Ctrl-C (a KeyboardInterrupt between two of the lone cycles): the intention is back in running, as the loop
    # holds it between cycles, and a run after it counts on to the end.
    (tmp_path / "c.asl").write_text("n(0).\n!c.\n+!c : n(X) & X < 500 <- Y = X + 1; -+n(Y); !c.\n"
                                    "+!c : n(X) <- .print(done, X).\n", encoding="utf-8")
    lines: list[str] = []
    system, diagnostics = load_system([(None, str(tmp_path / "c.asl"))], virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    reads = [0]
    stored = {"value": system.__dict__.pop("_stopped")}

    def get(self):
        reads[0] += 1
        if reads[0] == 300:
            raise KeyboardInterrupt
        return stored["value"]

    def put(self, value):
        stored["value"] = value

    system.__class__ = type("Interrupted", (type(system),), {"_stopped": property(get, put)})
    with pytest.raises(KeyboardInterrupt):
        system.run()
    agent = system.agents["c"]
    assert lines == [] and len(agent.intentions()) == 1 and 100 < agent.cycles < 1400, (lines, agent.cycles)
    system.run()
    assert lines == ["[c] done500"], lines
