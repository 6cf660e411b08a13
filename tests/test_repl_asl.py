"""``profeta repl`` on Jason's ``.asl`` agents and ``.mas2j`` projects (the transcripts: tests/golden/repl/asl_*.in)."""

from __future__ import annotations

import io
import sys
from pathlib import Path

from profeta_lang.cli import main
from profeta_lang.repl import Session
from profeta_lang.repl.asl import AslSession

ROOT = Path(__file__).resolve().parent.parent
COUNTER = "tests/data/asl/repl/counter.asl"


def _session(monkeypatch, path: str = COUNTER, **kw) -> tuple[AslSession, list[str]]:
    monkeypatch.chdir(ROOT)
    out: list[str] = []
    s = AslSession(out.append, **kw)
    assert s.load(path)
    return s, out


def test_every_bad_asl_line_leaves_the_session_and_the_agent_as_they_were(monkeypatch):
    s, out = _session(monkeypatch)
    before = [str(b) for b in s.agent.bb]
    for line in ["+", "-", "!", "?", ".", "+(", "+count(", "-count(9)", "+count(X)", "!nosuch", "?count(X",
                 ".my_name", ".nosuch(1)", ".fail", "agent nobody", "step -1", "advance x", "kb (", "~b", "!!"]:
        assert s.execute(line) is True
    assert [str(b) for b in s.agent.bb] == before
    assert len(s.agent.events) == 1  # the initial !start only
    assert all("Traceback" not in line for line in out)
    s.execute("run")
    assert "[counter] done" in out


def test_a_line_talks_to_the_agent_chosen(monkeypatch):
    s, out = _session(monkeypatch, "tests/data/asl/repl/pair.mas2j")
    assert s.prompt_text() == "profeta[alice]> "
    s.execute("agent bob")
    s.execute("+mood(good)")
    assert str(s.system.agents["bob"].bb.find(s.agent.bb.candidates(("mood", 1, False))[0])) == "mood(good)[source(self)]"
    assert not list(s.system.agents["alice"].bb)
    assert s.prompt_text() == "profeta[bob]> "


def test_advance_moves_virtual_time_and_wakes_what_falls_due(monkeypatch):
    s, out = _session(monkeypatch)
    s.execute("run")
    s.execute("!nap(2000)")
    s.execute("advance 1")
    assert "[counter] awake after 2000" not in out
    assert s.system.clock.now() == 1.0
    s.execute("advance 1.5")
    assert "[counter] awake after 2000" in out
    assert s.system.clock.now() == 2.5


def test_run_stops_at_its_cycle_limit_for_agents_that_never_rest(monkeypatch, tmp_path):
    (tmp_path / "busy.asl").write_text("!go.\n+!go <- !go.\n", encoding="utf-8")
    s, out = _session(monkeypatch, str(tmp_path / "busy.asl"))
    s.execute("run 50")
    assert out[-1].startswith("50 cycles run; now cycle 50") and "50 cycles (run N for more)" in out[-1]


def test_on_a_real_clock_advance_is_refused(monkeypatch):
    s, out = _session(monkeypatch, virtual=False)
    s.execute("advance 1")
    assert "<repl>:1:1: error: advance needs a virtual clock: start without --real-time" in "\n".join(out)


def test_completions_cover_commands_agents_goals_beliefs_and_internal_actions(monkeypatch):
    s, _ = _session(monkeypatch, "tests/data/asl/repl/pair.mas2j")
    words = s.completions()
    for w in ("agent", "kb", "alice", "bob", "greet", "hello", ".print", ".my_name", ".send"):
        assert w in words


def test_an_empty_asl_session_says_what_to_load(monkeypatch):
    out: list[str] = []
    s = AslSession(out.append)
    s.execute("kb")
    assert "no agent: load FILE.asl first" in out[0]


def test_a_pfa_session_sends_a_jason_file_to_its_own_session(monkeypatch):
    monkeypatch.chdir(ROOT)
    out: list[str] = []
    s = Session(out.append, virtual=True)
    s.execute(f"load {COUNTER}")
    assert f"<repl>:1:6: error: {COUNTER} is a Jason file: it has a session of its own" in out[0]
    assert f"hint: profeta repl {COUNTER}" in "\n".join(out)


def test_record_is_refused_for_an_asl_file(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr(sys, "stdin", io.StringIO("kb\n"))
    assert main(["repl", COUNTER, "--record", "x.jsonl"]) == 2
    assert "--record works with .pfa programs only" in capsys.readouterr().out
    assert not (ROOT / "x.jsonl").exists()


def test_a_file_with_errors_is_not_loaded_and_the_old_system_stays(monkeypatch, tmp_path):
    s, out = _session(monkeypatch)
    (tmp_path / "bad.asl").write_text("+!g <- .print(\"x\"\n", encoding="utf-8")
    assert s.load(str(tmp_path / "bad.asl")) is False
    assert any(line.startswith(f"{tmp_path / 'bad.asl'}:") and "error" in line for line in out)
    assert out[-1].endswith("not loaded: 1 error; the previous system is still loaded")
    assert s.agent.name == "counter"


def test_step_with_seconds_advances_as_advance_does_and_shows_the_cycles(monkeypatch):
    s, out = _session(monkeypatch)
    s.execute("run")
    s.execute("!nap(2000)")
    out.clear()
    s.execute("step 1s")
    assert s.system.clock.now() == 1.0 and "[counter] awake after 2000" not in out
    s.execute("step 1.5s")
    assert s.system.clock.now() == 2.5 and "[counter] awake after 2000" in out
    assert "[counter] cycle 14  t=2.000" in out  # what ran is traced, as step traces it
    out.clear()
    s.execute("step 0s")
    assert any("expected a number of cycles or of seconds: step N, step 5s" in line for line in out)
    assert s.system.clock.now() == 2.5
