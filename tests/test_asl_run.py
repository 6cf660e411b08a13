"""Jason's AgentSpeak running on this project: the rules of docs/semantics.md, "Jason's AgentSpeak" (R29-R31).

Each test writes a small ``.asl`` program of our own (none of Jason's files is
in this repository), runs it on a virtual clock, and checks what its agents
print, as Jason 3.3 prints it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from profeta_lang.asl import load_system
from profeta_lang.cli import main


def _run(tmp_path: Path, files: dict[str, str], start: str | None = None, **run) -> list[str]:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lines: list[str] = []
    first = start or next(iter(files))
    specs = [(None, str(tmp_path / first))] if first.endswith(".mas2j") else [
        (None, str(tmp_path / name)) for name in files if name.endswith(".asl")]
    system, diagnostics = load_system(specs, virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run(**run)
    return lines


# ---------------------------------------------------------------- R29 the reasoning cycle


def test_r29_events_are_taken_first_in_first_out_and_the_first_applicable_plan_is_chosen(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !g(1). !g(2). !g(3).
        +!g(X) : X > 2 <- .print("big ", X).
        +!g(X) : X > 1 <- .print("middle ", X).
        +!g(X) <- .print("small ", X).
    """})
    assert out == ["[a] small 1", "[a] middle 2", "[a] big 3"]


def test_r29_intentions_take_turns_one_step_each(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !a. !b.
        +!a <- .print(a1); .print(a2); .print(a3).
        +!b <- .print(b1); .print(b2); .print(b3).
    """})
    # As Jason 3.3 prints it: !b's intention starts a cycle after !a's (one event a cycle).
    assert out == ["[a] a1", "[a] a2", "[a] b1", "[a] a3", "[a] b2", "[a] b3"]


def test_r29_an_atomic_plan_runs_alone_until_it_ends(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !a. !b.
        @l[atomic] +!a <- .print(a1); .print(a2); .print(a3).
        +!b <- .print(b1); .print(b2).
    """})
    assert out == ["[a] a1", "[a] a2", "[a] a3", "[a] b1", "[a] b2"]


def test_r29_a_subgoal_suspends_its_intention_and_binds_its_variables(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !start.
        +!start <- !double(21, X); .print("X=", X).
        +!double(N, R) <- R = N * 2.
    """})
    assert out == ["[a] X=42"]


def test_r29_recursion_in_the_last_step_runs_in_constant_space(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        count(0).
        !count.
        +!count : count(X) & X < 20000 <- -+count(X + 1); !count.
        +!count : count(X) <- .print("counted ", X).
    """})
    assert out == ["[a] counted 20000"]


def test_r29_one_message_is_taken_a_cycle_and_tell_adds_the_sender_as_source(tmp_path):
    out = _run(tmp_path, {"bob.asl": """
        !go.
        +!go <- .send(maria, tell, vl(10)); .send(maria, tell, vl(20)); .send(maria, achieve, show).
    """, "maria.asl": """
        +vl(X)[source(A)] <- .print("got ", X, " from ", A).
        +!show[source(A)] <- .findall(V, vl(V), L); .print(A, " asked; I know ", L).
    """})
    assert out == ["[maria] got 10 from bob", "[maria] got 20 from bob", "[maria] bob asked; I know [20,10]"]


def test_r29_ask_one_waits_for_the_answer_and_ask_all_collects(tmp_path):
    out = _run(tmp_path, {"bob.asl": """
        !go.
        +!go <- .send(maria, askOne, vl(X), A); .print("one: ", A);
                .send(maria, askAll, vl(Y), L); .print("all: ", L);
                .send(maria, askOne, nothing(Z), N); .print("none: ", N).
    """, "maria.asl": """
        vl(1). vl(2).
    """})
    assert out == ["[bob] one: vl(1)[source(maria)]", "[bob] all: [vl(1)[source(maria)],vl(2)[source(maria)]]",
                   "[bob] none: false"]


# ---------------------------------------------------------------- R30 beliefs, events and failures


def test_r30_a_belief_added_by_a_plan_is_handled_in_the_same_intention_before_it_goes_on(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !go.
        +!go <- +seen(1); .print(after).
        +seen(X) <- .print("seen ", X).
    """})
    assert out == ["[a] seen 1", "[a] after"]


def test_r30_a_belief_added_with_a_new_focus_is_handled_in_an_intention_of_its_own(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !go.
        +!go <- ++seen(1); .print(after).
        +seen(X) <- .print("seen ", X).
    """})
    assert out == ["[a] after", "[a] seen 1"]


def test_r30_a_failure_plan_gets_jasons_error_annotations_and_the_caller_goes_on(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !test.
        +!test <- !g(X); .print("End, X=", X).
        +!g(X) <- !h(X).
        +!h(_) <- .fail.
        -!g(failure)[error(E), error_msg(M), code(C), code_line(L)] <- .print(E, " '", M, "' by ", C, " at ", L).
    """})
    assert out == ["[a] ia_failed '' by .fail at 5", "[a] End, X=failure"]


def test_r30_the_failure_search_goes_from_the_top_of_the_intention_as_jasons_does(tmp_path):
    # Each expected line is what Jason 3.3.0 prints for the same program.
    loop = _run(tmp_path, {"loop.asl": """
        !play(3).
        +!play(0) <- .print(done).
        +!play(N) : N == 3 | N == 1 <- .print("fail at ", N); .fail.
        +!play(N) <- .print("ok at ", N); !play(N-1).
        -!play(N) <- .print("recovered ", N); !play(N-1).
    """})  # play(1), posted by the failure plan of play(3), has its own -!play(1)
    assert loop == ["[loop] fail at 3", "[loop] recovered 3", "[loop] ok at 2", "[loop] fail at 1",
                    "[loop] recovered 1", "[loop] done"]
    below = _run(tmp_path, {"below.asl": """
        !top.
        +!top <- !a; .print("after a").
        -!top <- .print("top recovered").
        +!a <- .print(a); .fail.
        -!a <- .print("recovering a"); .fail.
    """})  # the failure plan of a fails: on to the goal below a
    assert below == ["[below] a", "[below] recovering a", "[below] top recovered"]
    again = _run(tmp_path, {"again.asl": """
        !a.
        +!a <- .print(a); .fail.
        -!a <- .print("recovering a"); !b.
        +!b <- .print(b); .fail.
    """}, max_cycles=40)  # b has no failure plan: the failure plan of a below it takes a's failure again
    assert again[:6] == ["[again] a", "[again] recovering a", "[again] b", "[again] recovering a", "[again] b",
                         "[again] recovering a"]


def test_r30_an_intention_that_grows_without_end_is_dropped(tmp_path):
    out = _run(tmp_path, {"deep.asl": """
        !d(0). !other.
        +!d(N) <- !d(N+1); .print(never).
        +!other <- .wait(1); .print("the agent goes on").
    """})
    assert out == ["[deep] the intention of +!d(0)[source(self)] has 100,000 plans on its stack: it is dropped "
                   "(a recursion or a failure that never ends?)",
                   "[deep] the agent goes on"]  # (virtual time moves when nothing else can run)


def test_r30_a_goal_without_a_plan_fails_with_no_relevant(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !test.
        +!test <- !missing.
        -!test[error(E)] <- .print("failed: ", E).
    """})
    assert out == ["[a] failed: no_relevant"]


def test_r30_rules_not_or_and_if_while_for(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        edge(a, b). edge(b, c). edge(c, d).
        path(X, Y) :- edge(X, Y).
        path(X, Y) :- edge(X, Z) & path(Z, Y).
        !go.
        +!go <- .findall(T, path(a, T), L); .print(L);
                if (path(d, _) | not edge(d, _)) { .print("d is a sink") } else { .print(no) };
                -+n(0); while (n(N) & N < 2) { .print("round ", N); -+n(N + 1) };
                for (.member(X, [1, 2, 3])) { .print(X * 10) }.
    """})
    assert out == ["[a] [b,c,d]", "[a] d is a sink", "[a] round 0", "[a] round 1", "[a] 10", "[a] 20", "[a] 30"]


def test_r30_for_takes_its_solutions_one_at_a_time_as_jasons_iterator_does(tmp_path):
    # The second a(X) queries b again after the body added b(y): a list made at the loop's start would not see it.
    out = _run(tmp_path, {"a.asl": """
        a(1). a(2). b(x).
        !go.
        +!go <- for (a(X) & b(Y)) { .print(X, Y); if (X == 1) { +b(y) } };
                for (.range(I, 1, 1000000000000)) { .print(I); if (I >= 2) { .fail } }.
        -!go <- .print("stopped").
    """})
    assert out == ["[a] 1x", "[a] 2y", "[a] 2x", "[a] 1", "[a] 2", "[a] stopped"]


def test_namespaces_are_listed_before_and_after_one_gets_a_property(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        ns1::b(1).
        !go.
        +!go <- .findall(N, .namespace(N), L); .print(L);
                .namespace_set_prop(ns2, colour, blue); .findall(M, .namespace(M), L2); .print(L2).
    """})
    assert out == ["[a] [default,ns1]", "[a] [default,ns1,ns2]"]


def test_r30_waits_on_the_virtual_clock_and_hard_deadlines(tmp_path):
    out = _run(tmp_path, {"a.asl": """
        !go.
        +!go <- !slow(5)[hard_deadline(2000)]; .wait(500); .nano_time(T); .print("t=", T div 1000000).
        +!slow(N) <- .wait(N * 1000); .print(done).
        -!slow(N)[error(E)] <- .print(E, " for ", N).
    """})
    assert out == ["[a] deadline_reached for 5", "[a] t=2500"]


# ---------------------------------------------------------------- R31 what .print writes


def test_r31_print_writes_as_jason_prints(tmp_path):
    out = _run(tmp_path, {"printer.asl": """
        !p.
        +!p <- .print("x=", 1.0, " y=", 2.5, " l=", [a, "s", 1], " f=", f(1, "two")[k], " ", 4/2, " ", 7 div 2).
    """})
    assert out == ['[printer] x=1 y=2.5 l=[a,"s",1] f=f(1,"two")[k] 2 3']


def test_r31_an_integer_beyond_a_double_s_exact_range_prints_as_jasons_double(tmp_path):
    # Jason's numbers are doubles; here an integer stays exact, and prints as Jason's would (Jason 3.3 printed
    # these very lines).
    out = _run(tmp_path, {"big.asl": """
        !p.
        +!p <- X = 2 ** 70; .print(X, " ", 3 ** 39, " ", 9007199254740993, " ", -X, " ", 2 ** 53).
    """})
    assert out == ["[big] 1.1805916207174113E21 4052555153018976256 9007199254740992 -1.1805916207174113E21 "
                   "9007199254740992"]


# ---------------------------------------------------------------- projects, environments, the command


def test_a_mas2j_starts_its_agents_with_copies_and_an_environment_class(tmp_path):
    out = _run(tmp_path, {"house.mas2j": """
        MAS house {
            environment: lights.Lights
            agents: keeper keeper.asl [goals="switch(on)"] #2;
        }
    """, "lights.py": """
from profeta_lang.asl import Environment
from profeta_lang.engine.asl.terms import Struct


class Lights(Environment):
    def init(self, args):
        self.add_percept(Struct("light", (Struct("off"),)))

    def execute_action(self, agent, action):
        if action.functor == "switch":
            self.clear_percepts()
            self.add_percept(Struct("light", action.args))
            return True
        return False
""", "keeper.asl": """
        +!switch(S) <- switch(S); .wait(10); ?light(L); .my_name(Me); .print(Me, " sees the light ", L).
        +!switch(S) <- .print(cannot).
    """}, start="house.mas2j")
    assert sorted(out) == ["[keeper1] keeper1 sees the light on", "[keeper2] keeper2 sees the light on"]


def test_profeta_run_reports_a_syntax_error_at_its_place_without_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.asl"
    bad.write_text("!go.\n+!go <- .print(hi)\n+!other <- true.\n", encoding="utf-8")
    assert main(["run", str(bad)]) != 0
    err = capsys.readouterr().err
    assert f"{bad}:2:" in err and "Traceback" not in err and "not run" in err


def test_profeta_run_runs_an_asl_file(tmp_path, capsys):
    (tmp_path / "hello.asl").write_text('!hello.\n+!hello <- .print("Hello, world!").\n', encoding="utf-8")
    assert main(["run", str(tmp_path / "hello.asl"), "--virtual-time"]) == 0
    assert capsys.readouterr().out == "[hello] Hello, world!\n"


@pytest.mark.parametrize("text, wanted", [
    ("!go.\n+!go <- .nosuchaction(1).\n", "unknown internal action .nosuchaction"),
    ("!go.\n+!go <- X = 1 div 0.\n", "No failure event was generated"),
    ("!go.\n+!go <- .fail.\n", "No failure event was generated for +!go[source(self)]"),
])
def test_an_action_that_fails_is_said_and_the_agent_goes_on(tmp_path, capsys, text, wanted):
    (tmp_path / "a.asl").write_text(text + "!after.\n+!after <- .print(still_here).\n", encoding="utf-8")
    assert main(["run", str(tmp_path / "a.asl"), "--virtual-time"]) == 0
    captured = capsys.readouterr()
    assert "[a] still_here" in captured.out and "Traceback" not in captured.out + captured.err
    assert wanted in captured.out


def test_r29_a_double_divided_by_zero_is_infinity_as_in_java(tmp_path):
    out = _run(tmp_path, {"b.asl": "!go.\n+!go <- X = 1 / 0; .print(X); Y = -1 / 0; .print(Y).\n"})
    assert out == ["[b] Infinity", "[b] -Infinity"]


def test_profeta_check_finds_an_unknown_internal_action_and_a_singleton_variable(tmp_path, capsys):
    path = tmp_path / "k.asl"
    path.write_text("!go.\n+!go : b(X) <- .prnt(hello).\n+!go <- .print(ok).\n", encoding="utf-8")
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert f"{path}:2:16: error: unknown internal action .prnt" in out and "did you mean `.print`?" in out
    assert "warning: the variable X occurs only once" in out and "1 error, 1 warning" in out


def test_an_internal_action_given_too_few_arguments_fails_with_wrong_arguments(tmp_path):
    # Jason: JasonException.createWrongArgumentNb, error(wrong_arguments); never a Python IndexError
    out = _run(tmp_path, {"a.asl": (
        "!s. !c.\n"
        "+!s <- .my_name; .print(never).\n"
        "-!s[error(E), error_msg(M)] <- .print(E, \": \", M).\n"
        "+!c : .my_name <- .print(never).\n"
        "+!c <- .print(\"the context failed, the next plan applies\").\n")})
    ctx = ("[a] error in the context of plan p__3[source(self),url(\"file:" + str(tmp_path / "a.asl") + "\")]: "
           "The internal action 'my_name' has not received the required number of argument(s).")
    assert out == [ctx, "[a] wrong_arguments: The internal action 'my_name' has not received the required number of "
                        "argument(s).", "[a] the context failed, the next plan applies"]


def test_create_agent_finds_its_file_on_the_project_source_path_not_in_the_current_directory(tmp_path, monkeypatch):
    """As Jason's SourcePath.fixPath: beside the project, in its source directories; beside a lone agent's file."""
    project = tmp_path / "proj"
    (project / "src" / "agt").mkdir(parents=True)
    (project / "p.mas2j").write_text('MAS p { agents: boss; aslSourcePath: "src/agt"; }\n', encoding="utf-8")
    (project / "src" / "agt" / "boss.asl").write_text(
        '!go.\n+!go <- .create_agent(kid, "kid.asl"); .create_agent(top, "top.asl").\n', encoding="utf-8")
    (project / "src" / "agt" / "kid.asl").write_text('!hi.\n+!hi <- .print("kid here").\n', encoding="utf-8")
    (project / "top.asl").write_text('!hi.\n+!hi <- .print("top here").\n', encoding="utf-8")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "kid.asl").write_text('!hi.\n+!hi <- .print("the wrong kid").\n', encoding="utf-8")
    monkeypatch.chdir(elsewhere)
    lines: list[str] = []
    system, diagnostics = load_system([(None, str(project / "p.mas2j"))], virtual=True, out=lines.append)
    assert system is not None, [str(d) for d in diagnostics]
    system.run(max_cycles=20)
    assert sorted(lines) == ["[kid] kid here", "[top] top here"]
    # a lone .asl agent: the file beside it
    lines.clear()
    system, _ = load_system([(None, str(project / "src" / "agt" / "boss.asl"))], virtual=True, out=lines.append)
    system.run(max_cycles=20)
    assert "[kid] kid here" in lines and any("top.asl" in line for line in lines)  # top.asl is not beside boss.asl


def test_waits_for_events_wake_as_a_scan_of_the_waiting_intentions_would(tmp_path):
    # The waits are filed by the event's key and first argument (engine/asl/waits.py): the same wakes, in the
    # order the waits began, as when every waiting intention was looked at.
    out = _run(tmp_path, {"w.asl": """
        !w(1). !w(2). !any. !x. !go.
        +!w(N) <- .wait({+ping(N)}); .print("woken ", N).
        +!any <- .wait({+ping(_)}); .print("any woken").
        +!x <- .wait({+X}, 50, T); .print("x woken by ", X).
        +!go <- .wait(1); +ping(2); +ping(1); +ping(3); .wait(100); +ping(4).
    """})
    assert out == ["[w] woken 2", "[w] any woken", "[w] x woken by ping(2)[source(self)]", "[w] woken 1"]
