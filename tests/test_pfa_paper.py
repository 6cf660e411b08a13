"""The paper's plan lines parse as written (Fig. 2, Fig. 3 part F, Programs 1, 3, 4), and the grammar ships."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from profeta_lang.core import ir
from profeta_lang.core.errors import Severity
from profeta_lang.pfa import compile_file, grammar_path, stdlib_dir

DATA = Path(__file__).parent / "data" / "pfa"
PAPER = DATA / "paper"
sys.path.insert(0, str(PAPER))
sys.path.insert(0, str(DATA / "examples"))

EXPECTED = {
    "fig2.pfa": (4, ["area-scan", "pick"]),
    "fig3.pfa": (2, []),
    "program1.pfa": (23, ["area-scan", "pick", "to-depot", "to-parking"]),
    "program3.pfa": (4, []),
    "program4.pfa": (3, []),
}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_paper_program_compiles(name):
    result = compile_file(str(PAPER / name))
    errors = [d.headline() for d in result.diagnostics if d.severity is Severity.ERROR]
    assert errors == []
    plans, stages = EXPECTED[name]
    assert len(result.program.plans) == plans
    assert list(result.program.stages) == stages


def test_program1_group_choice_on_move_command():
    program = compile_file(str(PAPER / "program1.pfa")).program
    obstacle = [str(p) for p in program.plans if p.trigger.atom.name == "obstacle"]
    assert obstacle == [
        '+obstacle() / moving_to("start") & pose("X", "Y", "_") >> [stop_robot(), dijkstra_move_to_excluding("start", "X", "Y")]',
        '+obstacle() / moving_to("c8") >> [stop_robot(), wait_seconds(30), drive_to("c8")]',
        '+obstacle() / moving_to("X") & pose("X", "Y", "_") >> [stop_robot(), dijkstra_move_to_excluding("X", "X", "Y")]',
        '+obstacle() / moving_to("p") & pose("X", "Y", "_") >> [stop_robot(), dijkstra_move_to_excluding("p", "X", "Y")]',
    ]
    assert [p.stage for p in program.plans if p.trigger.atom.name == "obstacle"] == [
        "area-scan", "area-scan", "to-depot", "to-parking",
    ]
    setup = program.setup
    assert [type(s).__name__ for s in setup] == ["InitialBelief"] * 4 + ["InitialGoal"]
    assert setup[-1].atom == ir.Atom("pick_new_pallet", ())


def test_fig3_setup_and_kinds():
    program = compile_file(str(PAPER / "fig3.pfa")).program
    first = program.plans[0]
    assert first.trigger == ir.Trigger(ir.TriggerKind.ADD, ir.Atom("belief1", (ir.Var("X"), ir.Var("Y"))), ir.BeliefKind.BELIEF)
    assert isinstance(first.body[0], ir.ActionCall) and first.body[0].impl.__name__ == "action_a"
    assert isinstance(first.body[1], ir.Achieve)
    assert isinstance(program.plans[1].body[0], ir.DelBelief)
    assert [type(s).__name__ for s in program.setup] == ["SensorSpec", "InitialBelief", "InitialBelief"]


def test_grammar_and_stdlib_are_found():
    assert grammar_path().is_file() and grammar_path().name == "profeta.lark"
    assert (stdlib_dir() / "nav.pfa").is_file()


def test_stdlib_include_by_name():
    result = compile_file(str(DATA / "examples" / "nav_demo.pfa"))
    assert result.program is not None, [d.headline() for d in result.diagnostics]
    names = [str(p.trigger) for p in result.program.plans]
    assert names == ["main()", 'go("dock")', "+path_completed()", "+obstacle()"]
    kinds = {d.name: d.kind for d in result.program.declarations}
    assert kinds["path_completed"] is ir.DeclKind.REACTOR and kinds["moving_to"] is ir.DeclKind.SINGLETON


def test_continuation_lines_and_comments(tmp_path):
    path = tmp_path / "c.pfa"
    path.write_text(
        "goal g/1  # a goal\n"
        'g("X") / \\\n'
        "    (lambda: X > 1) >> [ show_line(\"X\"),  # first\n"
        '                         show_line("X") ]\n'
    )
    program = compile_file(str(path)).program
    assert str(program.plans[0]) == 'g("X") / (lambda: X > 1) >> [show_line("X"), show_line("X")]'


def test_includes_relative_once_and_cyclic(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "common.pfa").write_text(
        'include "../main.pfa"\nbelief seen/1\n+seen("X") >> [ show_line("X") ]\n'
    )
    (tmp_path / "main.pfa").write_text(
        'include "lib/common"\ninclude "lib/common.pfa"\ngoal g/0\ng() >> [ +seen(1) ]\nachieve g()\n'
    )
    result = compile_file(str(tmp_path / "main.pfa"))
    assert result.program is not None, [d.headline() for d in result.diagnostics]
    assert [str(p.trigger) for p in result.program.plans] == ['+seen("X")', "g()"]
    assert len(result.program.setup) == 1
