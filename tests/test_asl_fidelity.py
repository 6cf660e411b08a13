"""Where the .asl engine follows Jason to the letter: messages through ``+!kqml_received``, failures of
goals from outside, plan labels and the numbers of renamed variables.

Each test writes its own small programs (none of Jason's files is in this
repository); the outputs asserted are the ones Jason 3.3.0 prints for them.
"""

from __future__ import annotations

from pathlib import Path

from profeta_lang.asl import load_system


def _run(tmp_path: Path, files: dict[str, str], **run) -> list[str]:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lines: list[str] = []
    specs = [(None, str(tmp_path / name)) for name in files if name.endswith(".asl")]
    system, diagnostics = load_system(specs, virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run(**run)
    return lines


# ---------------------------------------------------------------- messages


def test_a_kqml_received_plan_added_at_run_time_answers_the_ask_that_follows(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- .send(b, achieve, learn); .send(b, askOne, fullname, X); .print(X);
                   .send(b, askOne, other, Y); .print(Y).
    """, "b.asl": """
        +!learn <- .add_plan({+!kqml_received(S, askOne, fullname, Id) <- .send(S, tell, name("B. B."), Id)}, kk, begin).
    """})
    # the agent's own plan takes the ask it is for; the default handling answers the others
    assert out == ['[a] name("B. B.")[source(b)]', "[a] false"]


def test_a_kqml_received_plan_of_the_agents_own_comes_before_the_default_one_and_leaves_it_the_rest(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- .send(b, tell, secret(1)); .send(b, tell, open(2)); .wait(10);
                   .send(b, askOne, open(_), X); .print(X); .send(b, askOne, secret(_), Y); .print(Y).
    """, "b.asl": """
        +!kqml_received(S, tell, secret(N), _) <- .print("kept from the belief base: ", N).
    """})
    assert out == ["[b] kept from the belief base: 1", "[a] open(2)[source(b)[source(a)]]", "[a] false"]


def test_a_told_failure_plan_takes_a_goal_from_outside_that_has_no_plan(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- .send(b, tellHow, "-!hello(W) <- +failed(W)."); .wait(10); .send(b, achieve, hello(tom));
                   .wait(10); .send(b, askOne, failed(tom), X); .print(X);
                   .send(c, achieve, hello(ann)); .wait(10); .send(b, achieve, bye).
    """, "b.asl": "", "c.asl": """
        -!hello(W)[error(E), error_msg(M), code(C), source(S)] <- .print(E, " ", S); .print(M); .print(C).
    """})
    assert out == ["[a] failed(tom)[source(b)]", "[c] no_relevant a",
                   "[c] Found a goal for which there is no relevant plan: +!hello(ann)[source(a)]",
                   "[c] hello(ann)[source(a)]",
                   # with no failure plan either: Jason's two lines
                   "[b] No fail event was generated for +!bye[source(a)]",
                   "[b] Found a goal for which there is no relevant plan: +!bye[source(a)]"]


def test_a_tell_how_adds_its_plan_at_the_second_step_of_jasons_default_plan(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- .send(b, tellHow, "+!hello <- .print(hi)."); .send(b, achieve, hello).
    """, "b.asl": ""})
    # the achieve is taken at once, before the told plan is in the library
    assert out == ["[b] No fail event was generated for +!hello[source(a)]",
                   "[b] Found a goal for which there is no relevant plan: +!hello[source(a)]"]


def test_a_new_focus_goal_without_a_plan_goes_to_its_failure_plan(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- !!g(1); .print(go).
        -!g(X)[error(E)] <- .print("failed ", X, ": ", E).
    """})
    assert out == ["[a] go", "[a] failed 1: no_relevant"]


# ---------------------------------------------------------------- plan labels


def test_plan_labels_p_n_are_numbered_over_every_agent_of_the_system(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        +!g <- true.
        @named +!h <- true.
        +!i <- true.
    """, "b.asl": """
        !show.
        +!show <- .relevant_plans({+!show}, _, L); .print(L); .add_plan({+!later <- true});
                  .relevant_plans({+!later}, _, M); .print(M).
    """})
    # a's unlabelled plans are p__1 and p__2; b's first is p__3, and one added at run time p__4 (as Jason)
    assert out[0].startswith("[b] [p__3[source(self),url(") and out[1] == "[b] [p__4[source(self)]]", out


def test_the_plans_an_ask_how_answers_with_carry_the_source_of_the_agent_that_sent_them(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- .send(b, askHow, {+!hi}, L); .print(L).
    """, "b.asl": """
        @hi[atomic] +!hi <- .print(hi).
    """})
    url = f'url("file:{tmp_path / "b.asl"}")'
    assert out == [f"[a] [{{ @hi[atomic,source(b),{url}] +!hi <- .print(hi) }}]"]
