"""The pytest plugin on Jason's agents: ``profeta.run("agent.asl")``, ``run_asl``, golden logs and plan coverage."""

from __future__ import annotations

from pathlib import Path

import pytest

from profeta_lang.testing import LoadError, run_asl

ROOT = Path(__file__).resolve().parent.parent
COUNTER = ROOT / "tests" / "data" / "asl" / "repl" / "counter.asl"
PAIR = ROOT / "tests" / "data" / "asl" / "repl" / "pair.mas2j"

#: inner sessions do without hypothesis's plugin, which would cost a second to load each time
QUIET = ("-p", "no:hypothesispytest")

GREETER = """\
!greet(world).
+!greet(W) <- .print("hello, ", W).
+ping(N) <- .print("ping ", N).
+!never <- .print("no test asks for this").
"""


def _greeter(pytester: pytest.Pytester, word: str = "world") -> None:
    pytester.path.joinpath("greeter.asl").write_text(GREETER.replace("world", word), encoding="utf-8")


# ---------------------------------------------------------------- in pytester sessions


def test_an_asl_golden_log_is_written_by_profeta_update_then_compared(pytester):
    _greeter(pytester)
    pytester.makepyfile(test_greeter="""
        def test_greets(profeta):
            run = profeta.run("greeter.asl")
            assert run.printed() == ["hello, world"]
            profeta.golden("golden/greeter.out", run.output)
    """)
    pytester.runpytest(*QUIET).assert_outcomes(failed=1)
    written = pytester.runpytest("--profeta-update", *QUIET)
    written.assert_outcomes(passed=1)
    written.stdout.fnmatch_lines(["*profeta: golden files written*", "created: *golden/greeter.out"])
    assert (pytester.path / "golden" / "greeter.out").read_text(encoding="utf-8") == "[greeter] hello, world\n"
    pytester.runpytest(*QUIET).assert_outcomes(passed=1)
    _greeter(pytester, "moon")
    pytester.makepyfile(test_greeter="""
        def test_greets(profeta):
            profeta.golden("golden/greeter.out", profeta.run("greeter.asl").output)
    """)
    changed = pytester.runpytest(*QUIET)
    changed.assert_outcomes(failed=1)
    changed.stdout.fnmatch_lines(["-[[]greeter[]] hello, world", "+[[]greeter[]] hello, moon"])
    assert "Traceback" not in changed.stdout.str()


def test_profeta_coverage_lists_the_asl_plans_that_never_ran(pytester):
    _greeter(pytester)
    pytester.makepyfile(test_greeter="""
        def test_one(profeta):
            profeta.run("greeter.asl")

        def test_two(profeta):
            profeta.run("greeter.asl")
    """)
    result = pytester.runpytest("--profeta-coverage", *QUIET)
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines([
        "*profeta: plan coverage*",
        "runs  where  *stage  plan",
        "   2  greeter.asl:2 * +!greet(W)",
        "   0  greeter.asl:3 * +ping(N)   <- never ran",
        "   0  greeter.asl:4 * +!never   <- never ran",
        "1 of 3 plans ran (33%)",
    ])


def test_an_asl_file_with_errors_fails_the_test_with_its_diagnostics(pytester):
    pytester.path.joinpath("broken.asl").write_text("+!g <- .print(\"x\"\n", encoding="utf-8")
    pytester.makepyfile(test_broken="""
        def test_it(profeta):
            profeta.run("broken.asl")

        def test_an_option_of_pfa_runs(profeta):
            profeta.run("broken.asl", script=["at 1: +b(1)"])
    """)
    result = pytester.runpytest(*QUIET)
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines(["*broken.asl:1:*error*", "*broken.asl not run: 1 error(s)*",
                                 "*script: not an option of an .asl run (it takes capture, max_cycles, *"])
    assert "Traceback" not in result.stdout.str()


# ---------------------------------------------------------------- run_asl


def test_a_run_says_what_was_printed_believed_achieved_and_chosen():
    run = run_asl(COUNTER)
    assert run.outcome == "quiet" and not run.stopped
    assert run.printed() == ["counting", "tick 1", "tick 2", "tick 3", "done"]
    assert run.printed("counter") == run.printed() and run.printed("nobody") == []
    assert list(run.beliefs()) == ["count(3)[source(self)]", "limit(3)[source(self)]"]
    assert "count(3)" in run.beliefs() and "count(2)" not in run.beliefs()
    assert "done_enough" in run.beliefs()  # a rule, as a context sees it
    assert run.query("count(X) & limit(L)") == [{"X": 3, "L": 3}]
    assert run.beliefs().value("count(N)") == 3
    assert run.achieved() == ["tick", "start"]
    assert run.failed_goals() == []
    assert [p.label for p in run.plans()] == ["p__1", "p__3", "p__3", "p__3", "p__2"]
    assert run.chose("counter.asl:10") and run.chose("+!tick : done_enough") and not run.chose("p__8")


def test_goals_that_fail_are_named_whether_a_failure_plan_takes_them_or_not(tmp_path):
    (tmp_path / "f.asl").write_text(
        "!check(1). !check(-2). !boom. !nothing_for(x).\n"
        "+!check(X) <- X > 0; .print(\"positive \", X).\n"
        "-!check(X) <- .print(\"not positive: \", X).\n"
        "+!boom <- .fail.\n"
        "+!nothing_for(y).\n", encoding="utf-8")
    run = run_asl(tmp_path / "f.asl")
    assert run.printed() == ["positive 1", "not positive: -2"]
    assert sorted(run.failed_goals()) == ["boom", "check(-2)", "nothing_for(x)"]
    # R33: the goal its failure plan took is achieved when that plan ends; the one none took is not
    assert "check(1)" in run.achieved() and "check(-2)" in run.achieved() and "boom" not in run.achieved()
    assert run.chose("-!check(X)")
    assert "No failure event was generated for +!boom" in run.output
    assert str(tmp_path) not in run.output  # file positions reduced to file names, for golden files


def test_virtual_time_runs_to_until_and_max_cycles_stops_a_busy_agent(tmp_path):
    (tmp_path / "n.asl").write_text("!nap.\n+!nap <- .wait(5000); .print(\"awake\").\n", encoding="utf-8")
    early = run_asl(tmp_path / "n.asl", until=2.0)
    assert early.outcome == "time" and early.time == 2.0 and early.printed() == []
    late = run_asl(tmp_path / "n.asl", until=10.0)
    assert late.printed() == ["awake"] and late.time == 10.0 and [p.time for p in late.lines()] == [5.0]
    (tmp_path / "busy.asl").write_text("!go.\n+!go <- !go.\n", encoding="utf-8")
    assert run_asl(tmp_path / "busy.asl", max_cycles=2500).outcome == "cycles"
    assert run_asl(tmp_path / "busy.asl", wall_timeout=0.0).outcome == "wall_timeout"


def test_a_project_is_asked_agent_by_agent():
    run = run_asl(PAIR)
    assert run.agents == ["alice", "bob"]
    assert run.printed("bob") == ["hello from alice"] and run.printed("alice") == ["told bob"]
    assert run.query("hello(Who)[source(S)]", agent="bob") == [{"Who": "alice", "S": "alice"}]
    assert run.holds("not hello(_)", agent="alice")
    with pytest.raises(ValueError, match="say which agent: alice, bob"):
        run.beliefs()
    with pytest.raises(ValueError, match="no agent named carol"):
        run.beliefs("carol")
    assert run.achieved("alice") == ["greet"]


def test_stop_mas_ends_the_run_and_agents_created_later_are_watched(tmp_path):
    (tmp_path / "child.asl").write_text("!hi.\n+!hi <- .print(\"child here\").\n", encoding="utf-8")
    (tmp_path / "boss.asl").write_text(
        "!go.\n+!go <- .create_agent(kid, \"child.asl\"); .wait(100); .print(\"bye\"); .stopMAS.\n", encoding="utf-8")
    run = run_asl(tmp_path / "boss.asl")
    assert run.stopped and run.outcome == "stopped"
    assert run.printed("kid") == ["child here"] and "hi" in run.achieved("kid")


def test_a_missing_file_or_a_bad_query_is_said_plainly(tmp_path):
    with pytest.raises(LoadError, match="no such file"):
        run_asl(tmp_path / "none.asl")
    run = run_asl(COUNTER)
    with pytest.raises(ValueError, match="bad query 'count\\(X'"):
        run.query("count(X")


def test_the_watch_observes_through_the_tracer_hooks_and_changes_nothing_the_agents_do(tmp_path):
    """The watch is an observer beside a tracer: both see the run, and no agent's goal states are switched on."""
    from profeta_lang.asl import load_system
    from profeta_lang.engine.asl.trace import AslObservers, AslTracer, attach
    from profeta_lang.testing.asl_watch import AslWatch

    (tmp_path / "w.asl").write_text(
        "!a. +!a <- !b; .print(\"a done\"). +!b <- .print(\"in b\").\n"
        "+!c <- .fail. -!c <- .print(\"c failed\").\n"
        "+go <- .create_agent(helper, \"h.asl\").\n", encoding="utf-8")
    (tmp_path / "h.asl").write_text("!c. +!c <- .fail. -!c <- .print(\"helper's c failed\").\n", encoding="utf-8")
    system, _ = load_system([(None, str(tmp_path / "w.asl"))], virtual=True, out=lambda line: None)
    records: list[dict] = []
    tracer = AslTracer([records.append])
    attach(system, tracer)
    watch = AslWatch(system)
    assert isinstance(system.tracer, AslObservers) and system.tracer.observers == [tracer, watch]
    system.agents["w"].add_belief(system.parse_term("go[source(self)]"), None)
    system.run(max_cycles=50)
    assert [str(p) for p in watch.printed_lines] == ["[w] in b", "[w] a done", "[helper] helper's c failed"]
    assert [(g.goal, g.state) for g in watch.goals if g.agent == "w"] == [("b", "achieved"), ("a", "achieved")]
    assert [(g.goal, g.state) for g in watch.goals if g.agent == "helper"] == [("c", "failed"), ("c", "achieved")]
    assert [p.event for p in watch.plans if p.agent == "helper"] == ["+!c[source(self)]", "-!c"]
    assert not any(a._meta_plans for a in system.agents.values())  # no ^!g plan: no goal-state bookkeeping
    assert any(r["kind"] == "plan" and r["agent"] == "helper" for r in records)  # the tracer saw the new agent too
    watch.close()
    assert system.tracer is tracer and system.agents["helper"].tracer is tracer
