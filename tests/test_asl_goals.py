"""Jason's goals and intentions as the agent sees them: states, meta events, the terms of intentions.

Each test runs a small ``.asl`` program of our own on a virtual clock and checks
what it prints, as Jason 3.3's ``TransitionSystem``, ``Intention`` and the
internal actions of ``jason/stdlib`` (``.suspend``, ``.resume``, ``.desire``,
``.intend``, ``.succeed_goal``, ``.fail_goal``, ``.intention``) define it.
"""

from __future__ import annotations

from pathlib import Path

from profeta_lang.asl import load_system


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
