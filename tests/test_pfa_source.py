"""Reading .pfa files (pfa/source.py) and the checks on whole programs: bad bytes are reported where
they are, by `check`, `run` and `fmt` alike, never as a traceback."""

from __future__ import annotations

import sys
from pathlib import Path

from profeta_lang.cli import EXIT_FINDINGS, EXIT_LOAD, EXIT_OK, main
from profeta_lang.core.errors import Severity
from profeta_lang.pfa import compile_file, compile_text

EXAMPLES = Path(__file__).parent / "data" / "pfa" / "examples"
sys.path.insert(0, str(EXAMPLES))  # robot.py


def _file(tmp_path: Path, data: bytes) -> str:
    path = tmp_path / "prog.pfa"
    path.write_bytes(data)
    return str(path)


def test_a_latin1_file_is_reported_at_its_first_bad_byte(tmp_path, capsys):
    path = _file(tmp_path, 'goal g/0\ng() >> [ show_line("h\xe9llo") ]\n'.encode("latin-1"))
    (error,) = compile_file(path).diagnostics
    assert error.severity is Severity.ERROR
    assert (error.span.line, error.span.column) == (2, 22)
    assert "byte 0xe9 here is not UTF-8 text" in error.message
    for command in (["check"], ["run"], ["fmt"], ["fmt", "--check"]):
        assert main([*command, path]) in (EXIT_FINDINGS, EXIT_LOAD)
        out = capsys.readouterr()
        said = out.out + out.err  # check reports on stdout, the others on stderr
        assert f"{path}:2:22: error: byte 0xe9" in said and "Traceback" not in said, command


def test_a_binary_file_is_reported_as_binary(tmp_path, capsys):
    path = _file(tmp_path, b"goal g/0\n\x00\x01\xff\xfe binary")
    assert main(["fmt", path]) == EXIT_LOAD
    err = capsys.readouterr().err
    assert f"{path}:2:3: error: byte 0xff here is not UTF-8 text (the file holds NUL bytes" in err


def test_a_file_with_a_byte_order_mark_runs_and_formats(tmp_path, capsys):
    path = _file(tmp_path, "\ufeffgoal g/0\ng()  >>  [ show_line(\"h\u00e9\"), halt() ]\nachieve g()\n".encode("utf-8"))
    assert main(["run", path]) == EXIT_OK
    assert capsys.readouterr().out == "h\u00e9\n"
    assert main(["fmt", "--check", path]) == EXIT_FINDINGS
    assert main(["fmt", path]) == EXIT_OK
    assert Path(path).read_bytes() == "\ufeffgoal g/0\ng() >> [ show_line(\"h\u00e9\"), halt() ]\nachieve g()\n".encode("utf-8")
    assert main(["fmt", "--check", path]) == EXIT_OK


def test_no_blocking_wait_warning_without_sensors_or_within_the_poll_period():
    def warnings(text: str) -> list[str]:
        found = compile_text(text, str(EXAMPLES / "t.pfa")).diagnostics
        return [d.message for d in found if d.code == "blocking-wait"]

    base = "import robot\ngoal g/0\ng() >> [ wait_seconds(2) ]\nachieve g()\n"
    assert warnings(base) == []  # no sensor to starve
    assert len(warnings(base + "sensor ButtonSensor()\n")) == 1
    assert warnings(base + "sensor ButtonSensor()\noption poll_period = 5\n") == []
    assert warnings(base.replace("wait_seconds(2)", "wait_seconds(0.005)") + "sensor ButtonSensor()\n") == []


def test_a_program_with_input_gets_no_no_input_warning():
    for start in ("achieve g()", "believe b(1)"):
        text = f"goal g/0\nbelief b/1\ng() >> [ show_line(1) ]\n+b(\"X\") >> [ show_line(\"X\") ]\n{start}\n"
        assert not [d for d in compile_text(text, "t.pfa").diagnostics if d.code == "no-input"]
