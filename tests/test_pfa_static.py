"""Checking runs no code: Python modules are read with `ast`, includes are .pfa files only,
`if` conditions are decided only when no program code is needed; compiler follow-up findings."""

from __future__ import annotations

import json

from profeta_lang.cli import main
from profeta_lang.pfa import compile_file

ROBOT = '''
import pathlib
pathlib.Path(__file__).with_name("IMPORTED").write_text("the module ran")
from profeta_lang import Action, Sensor, SingletonBelief

class pose(SingletonBelief):
    """Where the robot is."""

class go(Action):
    """Drive to a place."""
    def execute(self):
        pass

class Bumper(Sensor):
    def __init__(self, side, gain=1.0):
        super().__init__()
    def sense(self):
        return None
'''


def _write(tmp_path, files: dict) -> None:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def _check_json(capsys, *args) -> list[dict]:
    main(["check", "--format", "json", *args])
    return json.loads(capsys.readouterr().out)["diagnostics"]


def test_check_reads_modules_without_running_them_and_import_runs_them(tmp_path, capsys):
    _write(tmp_path, {
        "robot.py": ROBOT,
        "p.pfa": 'import robot\n+pose("X") >> [ go("X") ]\nsensor Bumper("left", 2, 3)\nbelieve pose(1)\n',
    })
    found = _check_json(capsys, str(tmp_path / "p.pfa"))
    assert not (tmp_path / "IMPORTED").exists()
    # The names resolve (no "unknown name"), and the sensor's signature is checked from the source.
    assert [(d["severity"], d["code"]) for d in found] == [("error", "arity")]
    assert "Bumper" in found[0]["message"]
    again = _check_json(capsys, "--import", str(tmp_path / "p.pfa"))
    assert (tmp_path / "IMPORTED").exists()
    assert [d["code"] for d in again] == ["arity"]


def test_star_imports_are_followed_through_a_package(tmp_path):
    _write(tmp_path, {
        "bot/__init__.py": "from .acts import *\nfrom .world import at\n",
        "bot/acts.py": "import profeta_lang as p\nclass wave(p.Action):\n    pass\nclass _hidden(p.Action):\n    pass\n",
        "bot/world.py": "from profeta_lang import Belief\nclass Base(Belief):\n    pass\nclass at(Base):\n    name = 'where'\n",
        "p.pfa": "from bot import *\n+at(1) >> [ wave(), _hidden() ]\n",
    })
    result = compile_file(str(tmp_path / "p.pfa"), run_imports=False)
    messages = [d.message for d in result.diagnostics]
    assert messages == ["unknown name `_hidden`: not a declared belief or goal, nor an imported action"]
    assert result.entities["at"].cls.name == "where"
    assert result.entities["wave"].cls.__doc__ is None


def test_a_missing_module_is_still_an_error_without_running_anything(tmp_path):
    _write(tmp_path, {"p.pfa": "import no_such_module_here\ngoal g/0\ng() >> [ show(1) ]\nachieve g()\n"})
    result = compile_file(str(tmp_path / "p.pfa"), run_imports=False)
    assert [d.code for d in result.diagnostics] == ["import"]


def test_include_refuses_a_file_that_is_not_pfa_without_echoing_it(tmp_path, capsys):
    _write(tmp_path, {"secret.txt": "root:x:0:0:the secret line\n", "p.pfa": 'include "secret.txt"\n'})
    code = main(["check", str(tmp_path / "p.pfa")])
    out = capsys.readouterr().out
    assert code == 1
    assert "is not one, so it is not read" in out
    assert "the secret line" not in out


def test_an_include_cycle_is_reported_naming_the_files(tmp_path):
    _write(tmp_path, {
        "a.pfa": 'include "b.pfa"\nbelief x/0\n+x() >> [ show(1) ]\n',
        "b.pfa": 'include "a.pfa"\n',
    })
    result = compile_file(str(tmp_path / "a.pfa"))
    cycles = [d for d in result.diagnostics if d.code == "include-cycle"]
    assert [d.message.split(";")[0] for d in cycles] == ["include cycle: a.pfa -> b.pfa -> a.pfa"]
    assert cycles[0].span.file.endswith("b.pfa")


def test_an_if_on_python_values_is_not_run_and_every_branch_is_checked(tmp_path):
    _write(tmp_path, {
        "robot.py": ROBOT,
        "p.pfa": (
            "import robot\n"
            "def g(cmd):\n"
            "    if robot.pathlib.Path('x').exists():\n"
            "        +pose(1) >> [ cmd(1) ]\n"
            "    else:\n"
            "        +pose(2) >> [ undefined_thing() ]\n"
            "g(go)\n"
        ),
    })
    result = compile_file(str(tmp_path / "p.pfa"), run_imports=False)
    assert not (tmp_path / "IMPORTED").exists()
    codes = [(d.severity.value, d.code) for d in result.diagnostics]
    assert ("note", "if-undecided") in codes
    assert ("error", "undeclared") in codes  # the else branch was checked too
    assert [p.trigger.atom.args for p in result.plans] == [(1,)]  # only the first branch's plans stand


def test_an_if_on_constants_is_decided_without_a_note(tmp_path):
    _write(tmp_path, {
        "p.pfa": "belief b/1\nconst FAST = 3\nif FAST * 2 > 5 and 'a' in ('a', 'b'):\n    +b(1) >> [ show(1) ]\nelse:\n"
                 "    +b(2) >> [ nothing_here() ]\nbelieve b(0)\n",
    })
    result = compile_file(str(tmp_path / "p.pfa"), run_imports=False)
    assert result.diagnostics == []
    assert [p.trigger.atom.args for p in result.plans] == [(1,)]


def test_a_goal_plan_dropped_for_an_error_does_not_also_report_the_goal_as_unachieved(tmp_path):
    _write(tmp_path, {
        "p.pfa": 'goal main/0, other/0\nstage("two")\nmain() >> [ nosuch(), set_stage("two") ]\n'
                 "+start() >> [ other() ]\nachieve main()\n",
    })
    result = compile_file(str(tmp_path / "p.pfa"))
    found = [(d.code, d.message) for d in result.diagnostics]
    assert [c for c, _ in found] == ["undeclared", "no-plan"]
    assert "`other`" in found[1][1]  # a goal nobody wrote a plan for is still reported
