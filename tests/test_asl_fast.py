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
