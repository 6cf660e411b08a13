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


_BAD_MODULES = {
    "base_exception": "class Boom(BaseException):\n    pass\n\nraise Boom('bang')\n",
    "str_raises": "class E(Exception):\n    def __str__(self):\n        raise RuntimeError('no str')\n\nraise E()\n",
    "exits": "import sys\nsys.exit(7)\n",
}


def _importer(tmp_path, module, body):
    (tmp_path / f"{module}.py").write_text(body)
    path = tmp_path / f"{module}_main.pfa"
    path.write_text(f"goal g/0\nimport {module}\ng() >> [ nop() ]\nachieve g()\n")
    return path


def _forget(tmp_path, module):
    sys.modules.pop(module, None)
    while str(tmp_path) in sys.path:
        sys.path.remove(str(tmp_path))


def test_a_module_that_raises_anything_at_import_is_a_diagnostic_at_the_import_line(tmp_path, capsys):
    """A BaseException, an exception whose str() raises, sys.exit(7): each one line at `import`, no traceback."""
    from profeta_lang.cli import main

    for module, body in _BAD_MODULES.items():
        path = _importer(tmp_path, module, body)
        try:
            for argv, expected in ((["check", "--import", str(path)], 1), (["run", "--max-cycles", "5", str(path)], 3)):
                assert main(argv) == expected, (module, argv)
                said = capsys.readouterr()
                err = said.out + said.err  # check reports on stdout, run on stderr
                assert "Traceback" not in err, (module, err)
                assert f"{path}:2:8: error: importing `{module}` failed" in err, (module, err)
        finally:
            _forget(tmp_path, module)
    err_of_exit = None
    path = _importer(tmp_path, "exits", _BAD_MODULES["exits"])
    try:
        main(["check", "--import", str(path)])
        err_of_exit = capsys.readouterr().out
    finally:
        _forget(tmp_path, "exits")
    assert "sys.exit(7)" in err_of_exit


def test_r21_timeout_covers_loading_a_module_that_sleeps_at_import(tmp_path, capsys):
    from profeta_lang.cli import main

    path = _importer(tmp_path, "sleeps_at_import", "import time\ntime.sleep(60)\n")
    try:
        assert main(["run", "--timeout", "0.3", str(path)]) == 124
    finally:
        _forget(tmp_path, "sleeps_at_import")
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert f"{path}:2:8: error: importing `sleeps_at_import` did not finish within the 0.3 s of --timeout" in err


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
