"""``profeta run x.asl --trace/--trace-json/--record/--replay`` and ``profeta graph x.asl`` (docs/trace.md, docs/jason.md).

Each test writes small ``.asl`` programs of our own (and, for record and
replay, a Python environment class) and runs them through the command.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

from profeta_lang.cli import main

COUNT = """c(0).
!count.
+!count : c(N) & N < 2 <- .print("n=", N); -+c(N+1); !count.
+!count <- !risky(1); !lost.
+!risky(X) <- .fail.
-!risky(X)[error(E)] <- .print("risky failed: ", E).
+!lost <- .fail.
+c(N) : N > 1 <- .print("big ", N).
"""


def _write(tmp_path: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        (tmp_path / name).write_text(text, encoding="utf-8")


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["run", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


# ---------------------------------------------------------------- --trace


def test_trace_shows_each_cycles_event_plan_bindings_steps_beliefs_failures_and_drops(tmp_path, capsys):
    _write(tmp_path, {"count.asl": COUNT})
    f = str(tmp_path / "count.asl")
    code, out, err = _run(capsys, f, "--virtual-time", "--trace")
    assert code == 0 and "Traceback" not in err
    assert out.startswith('[count] n=0\n')  # the program's own output stays on stdout
    lines = err.splitlines()
    assert "[count] cycle 2  t=0.000" in lines  # cycle 1 took the +c(0) event
    assert "  event +!count[source(self)]" in lines
    assert f"  plan  @p__1 +!count : (c(N) & (N < 2))  [{f}:3]  N=0  for +!count[source(self)]" in lines
    assert '  step  .print("n=",0)' in lines
    assert "  step  -+c(1)" in lines
    assert "  bel   -c(0)[source(self)]" in lines and "  bel   +c(1)[source(self)]" in lines
    assert f"  fail  ia_failed  [{f}:5]  in +!risky(1)[source(self)]" in lines
    failure_plan = next(line for line in lines if line.startswith("  plan  @p__4 -!risky(X)[error(E)]"))
    assert "X=1, E=ia_failed" in failure_plan
    assert 'for -!risky(1)[source(self),error(ia_failed),error_msg(""),code(.fail),' in failure_plan
    assert "  drop  1 intention (+!count[source(self)]): no failure plan" in lines


def test_trace_shows_messages_out_and_in_and_waits(tmp_path, capsys):
    _write(tmp_path, {"bob.asl": "!hi.\n+!hi <- .wait(5); .send(alice, tell, hello(1)).\n",
                      "alice.asl": '+hello(X)[source(S)] <- .print("hello from ", S).\n'})
    code, out, err = _run(capsys, str(tmp_path / "bob.asl"), str(tmp_path / "alice.asl"), "--virtual-time", "-v")
    assert code == 0 and out == "[alice] hello from bob\n"
    lines = err.splitlines()
    assert "  wait  5 ms until t=0.005" in lines
    assert "  send  tell hello(1)  to alice  (mid1)" in lines
    assert "  recv  tell hello(1)  from bob  (mid1)" in lines
    assert "  bel   +hello(1)[source(bob)]" in lines
    # each agent's cycles under its own name
    assert any(line.startswith("[alice] cycle ") for line in lines) and any(line.startswith("[bob] cycle ") for line in lines)


def test_a_system_not_traced_has_no_tracer(tmp_path):
    from profeta_lang.asl import load_system

    _write(tmp_path, {"count.asl": COUNT})
    system, _ = load_system([(None, str(tmp_path / "count.asl"))], virtual=True, out=lambda line: None)
    system.run()
    assert system.tracer is None and all(a.tracer is None for a in system.agents.values())


# ---------------------------------------------------------------- --trace-json


def test_trace_json_writes_one_documented_record_per_line(tmp_path, capsys):
    _write(tmp_path, {"count.asl": COUNT})
    trace = tmp_path / "t.jsonl"
    code, _, err = _run(capsys, str(tmp_path / "count.asl"), "--virtual-time", "--trace-json", str(trace))
    assert code == 0 and err == ""  # --trace-json alone prints nothing
    records = [json.loads(line) for line in trace.read_text().splitlines()]
    assert all({"agent", "cycle", "time", "kind"} <= set(r) for r in records)
    by_kind: dict[str, list] = {}
    for r in records:
        by_kind.setdefault(r["kind"], []).append(r)
    assert {"cycle", "event", "plan", "no_plan", "step", "belief_added", "belief_removed", "failure",
            "intentions_dropped"} <= set(by_kind)
    plan = by_kind["plan"][0]
    assert plan["label"] == "p__1" and plan["for"] == "+!count[source(self)]" and plan["bindings"] == {"N": "0"}
    assert plan["at"].endswith("count.asl:3")
    failure = by_kind["failure"][0]
    assert failure["error"] == "ia_failed" and failure["goal"] == "+!risky(1)[source(self)]"
    assert {"step": ".fail", "plan": "p__3"}.items() <= next(r for r in by_kind["step"] if r["step"] == ".fail").items()


# ---------------------------------------------------------------- --record / --replay

TABLE = '''
import random
from profeta_lang.asl import Environment
from profeta_lang.engine.asl.terms import Struct


class Table(Environment):
    def init(self, args):
        self.add_percept(Struct("open"))

    def execute_action(self, agent, action):
        if action.functor == "roll":
            n = random.randint(1, 6)   # the environment's own draw
            print(f"table: {agent} rolls {n}", flush=True)
            self.remove_percept(*[p for p in self.percepts_list(agent) if p.functor == "rolled"], agent=agent)
            self.add_percept(Struct("rolled", (n,)), agent=agent)
            return n != 6
        return False
'''

PLAYER = """!play(4).
+!play(0) <- .print(done).
+!play(N) : open <- .random(R); X = math.floor(R * 1000); .print("draw ", X); roll; .wait(2); !show; !play(N-1).
-!play(N) <- .print("the roll failed"); !play(N-1).
+!show : rolled(V) <- .time(H, M, S, MS); .nano_time(T); .print("saw ", V, " at ", MS, " ms, ", T).
+rolled(V) : V > 4 <- .print("high ", V).
"""


def _dice(tmp_path: Path, module: str) -> str:
    # A module name of its own per test: the environment is imported into this process.
    _write(tmp_path, {"dice.mas2j": f"MAS dice {{\n environment: {module}.Table\n agents: player player.asl #2;\n}}\n",
                      f"{module}.py": TABLE, "player.asl": PLAYER})
    return str(tmp_path / "dice.mas2j")


def test_replay_makes_the_same_decisions_from_random_draws_percepts_and_the_real_clock(tmp_path, capsys):
    project = _dice(tmp_path, "table_real")
    rec, t1, t2 = (str(tmp_path / n) for n in ("run.rec", "t1.jsonl", "t2.jsonl"))
    code, recorded, err = _run(capsys, project, "--real-time", "--record", rec, "--trace-json", t1)
    assert code == 0 and err == ""
    assert recorded.count("draw ") == 8 and "table: player1 rolls" in recorded and " ms, " in recorded
    code, replayed, err = _run(capsys, project, "--replay", rec, "--trace-json", t2)
    assert code == 0 and err == ""
    assert replayed == recorded  # the agents' output, the environment's too (its generator restored)
    assert Path(t2).read_text() == Path(t1).read_text()  # the same decisions, cycle by cycle
    lines = [json.loads(line) for line in Path(rec).read_text().splitlines()]
    assert lines[0]["format"] == "profeta-asl-record/1" and lines[0]["clock"] == "real"
    assert {l["agent"] for l in lines if "random" in l} == {"player1", "player2"}
    assert any("percepts" in l for l in lines) and any("action" in l for l in lines)
    assert lines[-1]["end"] > 0 and lines[-1]["exit"] == 0


def test_a_replay_takes_its_draws_from_the_recording(tmp_path, capsys):
    project = _dice(tmp_path, "table_draws")
    rec = tmp_path / "run.rec"
    _, recorded, _ = _run(capsys, project, "--virtual-time", "--record", str(rec))
    lines = rec.read_text().splitlines()
    edited = [json.dumps(dict(json.loads(l), random=12345)) if '"random"' in l else l for l in lines]
    rec.write_text("\n".join(edited) + "\n")
    _, replayed, _ = _run(capsys, project, "--replay", str(rec))
    draws = lambda text: [l for l in text.splitlines() if "draw" in l]  # noqa: E731
    assert draws(replayed) != draws(recorded)
    first = [line.split()[-1] for line in draws(replayed)[:2]]
    assert first[0] == first[1]  # both generators start from the one state written in


def test_replay_without_the_environment_keeps_the_agents_decisions(tmp_path, capsys):
    project = _dice(tmp_path, "table_quiet")
    rec = str(tmp_path / "run.rec")
    _, recorded, _ = _run(capsys, project, "--virtual-time", "--record", rec)
    code, replayed, err = _run(capsys, project, "--replay", rec, "--no-sensors")
    assert code == 0 and err == ""
    assert "table:" not in replayed  # the environment was not asked
    assert replayed == "".join(l + "\n" for l in recorded.splitlines() if not l.startswith("table:"))


def test_replaying_a_recording_of_other_sources_is_a_clear_error(tmp_path, capsys):
    project = _dice(tmp_path, "table_other")
    rec = str(tmp_path / "run.rec")
    _run(capsys, project, "--virtual-time", "--record", rec)
    _write(tmp_path, {"count.asl": COUNT})
    code, out, err = _run(capsys, str(tmp_path / "count.asl"), "--replay", rec)
    assert code == 3 and out == "" and "Traceback" not in err
    assert f"{rec} was recorded from {project}, not from {tmp_path / 'count.asl'}" in err
    (tmp_path / "player.asl").write_text(PLAYER + "+!other <- true.\n")  # the same project, edited
    code, _, err = _run(capsys, project, "--replay", rec)
    assert code == 3 and "a replay needs the same sources" in err


def test_replaying_a_pfa_recording_or_a_bad_file_is_a_clear_error(tmp_path, capsys):
    _write(tmp_path, {"count.asl": COUNT, "pfa.rec": '{"format": "profeta-record/1"}\n', "bad.rec": "not json\n"})
    code, _, err = _run(capsys, str(tmp_path / "count.asl"), "--replay", str(tmp_path / "pfa.rec"))
    assert code == 3 and "is the recording of a .pfa program, not of .asl agents" in err
    code, _, err = _run(capsys, str(tmp_path / "count.asl"), "--replay", str(tmp_path / "bad.rec"))
    assert code == 3 and f"{tmp_path / 'bad.rec'}:1: not a JSON line" in err and "Traceback" not in err


def test_a_recording_cut_short_replays_as_far_as_it_goes(tmp_path, capsys):
    project = _dice(tmp_path, "table_cut")
    rec = tmp_path / "run.rec"
    _, recorded, _ = _run(capsys, project, "--virtual-time", "--record", str(rec))
    lines = rec.read_text().splitlines()
    cut = next(i for i, l in enumerate(lines) if '"action"' in l and '"c": 1' not in l[:40]) + 4
    rec.write_text("\n".join(lines[:cut]) + "\n")
    code, replayed, err = _run(capsys, project, "--replay", str(rec))
    assert "the recording is cut short" in err and "Traceback" not in err
    assert recorded.startswith(replayed) and replayed != recorded


# ---------------------------------------------------------------- profeta graph


def test_graph_of_an_asl_file_shows_which_plan_posts_which_goal(tmp_path, capsys):
    _write(tmp_path, {"count.asl": COUNT + "+!spawn <- !!count; !nowhere(1).\n"})
    assert main(["graph", str(tmp_path / "count.asl")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "flowchart LR"
    ids = {m.group(2): m.group(1) for m in (re.match(r'^    (n\d+)\(?\["(.*)"\]\)?$', line) for line in out) if m}
    edge = lambda a, arrow, label, b: f'    {ids[a]} {arrow}|"{label}"| {ids[b]}' in out  # noqa: E731
    assert edge("(start)", "-->", "!", "+!count")
    assert edge("+!count", "-->", "!", "+!count") and edge("+!count", "-->", "!", "+!risky/1")
    assert edge("+!risky/1", "-.->", "fails", "-!risky/1") and edge("+!count", "-->", "!", "+!lost")
    assert edge("+!count", "-->", "+b", "+c/1") and edge("+!spawn", "==>", "!!", "+!count")
    assert f"    style {ids['+!nowhere/1']} stroke-dasharray: 5 5" in out  # no plan takes it


def test_graph_of_a_project_in_dot_has_a_cluster_per_source(tmp_path, capsys):
    _write(tmp_path, {"p.mas2j": 'MAS p {\n agents: a a.asl [goals="go"]; b b.asl;\n}\n',
                      "a.asl": "+!go <- !!step.\n+!step <- true.\n", "b.asl": "!start.\n+!start <- ?where(X).\n+?where(1).\n"})
    assert main(["graph", str(tmp_path / "p.mas2j"), "--format", "dot"]) == 0
    out = capsys.readouterr().out
    assert 'label="a (a.asl)";' in out and 'label="b (b.asl)";' in out
    assert '"0:(start)" -> "0:+!go" [label="!"];' in out
    assert '"0:+!go" -> "0:+!step" [label="!!", style=bold];' in out
    assert '"1:+!start" -> "1:+?where/1" [label="?"];' in out


def test_graph_of_an_asl_file_with_an_error_says_where_without_a_traceback(tmp_path, capsys):
    _write(tmp_path, {"bad.asl": "!go.\n+!go <- .print(hi)\n+!other <- true.\n"})
    assert main(["graph", str(tmp_path / "bad.asl")]) == 3
    err = capsys.readouterr().err
    assert f"{tmp_path / 'bad.asl'}:2:" in err and "no diagram: 1 error" in err and "Traceback" not in err


# ---------------------------------------------------------------- --timeout, --until-idle


def test_timeout_ends_an_asl_run_that_would_go_on_with_the_limits_exit_status(tmp_path, capsys):
    _write(tmp_path, {"loop.asl": "!go.\n+!go <- .wait(50); !go.\n+!never <- .wait(100000).\n"})
    rec = str(tmp_path / "run.rec")
    code, out, err = _run(capsys, str(tmp_path / "loop.asl"), "--timeout", "0.3", "--record", rec)
    assert code == 124  # as a .pfa program's --timeout
    assert err == "profeta: time limit reached before .stopMAS\n"
    end = json.loads(Path(rec).read_text().splitlines()[-1])
    assert end["outcome"] == "timeout" and end["exit"] == 124 and end["end"] > 0
    code, out, err = _run(capsys, str(tmp_path / "loop.asl"), "--replay", rec)
    assert code == 124 and "Traceback" not in err  # ends where the recorded run ended, with its status


def test_timeout_cuts_a_long_wait_on_the_real_clock_short(tmp_path, capsys):
    _write(tmp_path, {"slow.asl": '!go.\n+!go <- .wait(600000); .print("late").\n'})
    code, out, err = _run(capsys, str(tmp_path / "slow.asl"), "--timeout", "0.2")
    assert code == 124 and out == ""  # (600 s not waited out: the test would time out)


def test_until_idle_ends_an_asl_run_when_nothing_is_left_with_status_0(tmp_path, capsys):
    _write(tmp_path, {"count.asl": COUNT})
    code, out, err = _run(capsys, str(tmp_path / "count.asl"), "--until-idle", "--timeout", "30")
    assert code == 0 and "[count] big 2" in out
