"""Python modules imported by .pfa files: each file gets the module next to it."""

from __future__ import annotations

import sys
import textwrap

from profeta_lang import Engine, VirtualClock
from profeta_lang.pfa import load_program


def _program(folder, value):
    folder.mkdir()
    (folder / "pfa_helpers_same_name.py").write_text(
        textwrap.dedent(
            f"""
            from profeta_lang import Action

            VALUE = {value!r}

            class report(Action):
                def execute(self):
                    print("report", VALUE, *self.args)
            """
        )
    )
    path = folder / "main.pfa"
    path.write_text(
        "from pfa_helpers_same_name import report, VALUE\n"
        "goal go/0\n"
        'go() / (lambda: VALUE == "%s") >> [ report("guard") ]\n'
        "achieve go()\n" % value
    )
    return path


def _run(path, capsys):
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    engine.load(load_program(str(path)))
    engine.run(stop_when_idle=True)
    return capsys.readouterr().out.split("\n")


def test_two_programs_with_same_named_modules_each_get_their_own(tmp_path, capsys):
    first = _program(tmp_path / "one", "first")
    second = _program(tmp_path / "two", "second")
    try:
        assert _run(first, capsys) == ["report first guard", ""]
        # The guard and the action both come from the second folder's module.
        assert _run(second, capsys) == ["report second guard", ""]
        # Loading the first again takes its own module back.
        assert _run(first, capsys) == ["report first guard", ""]
    finally:
        sys.modules.pop("pfa_helpers_same_name", None)
        for folder in (tmp_path / "one", tmp_path / "two"):
            while str(folder) in sys.path:
                sys.path.remove(str(folder))


def test_a_declaration_a_module_refuses_is_reported_at_the_users_line(tmp_path):
    """A module that raises one of the project's errors with a span (ROS 2 bindings do) is reported there."""
    from profeta_lang.cli import main

    (tmp_path / "decl_mod.py").write_text(
        "from profeta_lang.core.errors import SemanticError\nfrom profeta_lang.core.ir import Span\n"
        "raise SemanticError('unknown message type', Span(__file__, 3, 1), 'did you mean Pose?')\n"
    )
    (tmp_path / "p.pfa").write_text("import decl_mod\ngoal g/0\ng() >> [ nop() ]\nachieve g()\n")
    from profeta_lang.pfa import compile_file

    result = compile_file(str(tmp_path / "p.pfa"))
    errors = [d for d in result.diagnostics if d.severity.value == "error"]
    assert len(errors) == 1
    assert errors[0].span.file.endswith("decl_mod.py") and errors[0].span.line == 3
    assert errors[0].message == "unknown message type"
    assert "the module is imported at" in errors[0].hint and "p.pfa:1" in errors[0].hint
    assert main(["check", "--import", str(tmp_path / "p.pfa")]) == 1


def test_load_program_and_compile_file_take_a_path_object(tmp_path, capsys):
    """``profeta.path()`` of the pytest plugin gives a Path: the loaders take one as they take a str."""
    from pathlib import Path

    from profeta_lang.core.errors import SemanticError
    from profeta_lang.pfa import compile_file

    path = _program(tmp_path / "one", "first")
    try:
        engine = Engine(VirtualClock(), reporter=lambda d: None)
        engine.load(load_program(Path(path)))
        engine.run(stop_when_idle=True)
        assert capsys.readouterr().out == "report first guard\n"
        assert compile_file(Path(path)).program is not None
        bad = tmp_path / "bad.pfa"
        bad.write_text("achieve nowhere()\n")
        try:
            load_program(Path(bad))
        except SemanticError as error:
            assert error.span.file == str(bad)
        else:
            raise AssertionError("an undeclared goal loaded")
    finally:
        sys.modules.pop("pfa_helpers_same_name", None)
        while str(tmp_path / "one") in sys.path:
            sys.path.remove(str(tmp_path / "one"))
