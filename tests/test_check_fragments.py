"""`profeta check` on an include fragment: checked as part of the program that includes it (pfa/fragment.py)."""

from __future__ import annotations

import json
from pathlib import Path

from profeta_lang.cli import EXIT_FINDINGS, EXIT_OK, main
from profeta_lang.pfa.compile.fragment import check_file, includers

ROOT = Path(__file__).resolve().parent.parent

MAIN = 'reactor ping/1\ninclude "part.pfa"\nbelieve ping("a")\n'
# `ping` is declared by MAIN: alone, each use of it is an error; line 2 has a real one (`Y`, not "Y").
PART = '+ping("X") / (lambda: X != "c") >> [ show_line("X") ]\n+ping("c") >> [ show_line(Y) ]\n'


def _pair(folder: Path, part: str = PART, main: str = MAIN) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "main.pfa").write_text(main, encoding="utf-8")
    (folder / "part.pfa").write_text(part, encoding="utf-8")


def test_the_fleet_fragment_is_clean_checked_through_its_includer(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert main(["check", "programs/fleet_aisle.pfa"]) == EXIT_OK
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err == "profeta: programs/fleet_aisle.pfa: checked as included by programs/fleet_forklift.pfa\n"


def test_a_declarations_library_is_not_told_its_names_are_unused(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    # Declarations and no plans: a library, clean alone (its names are for the files that include it).
    assert main(["check", "--werror", "programs/fleet.pfa"]) == EXIT_OK
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""
    # The ROS 2 bindings, the same (without the ros2 extra, its one warning says the ROS types are not checked).
    main(["check", "programs/ros2/forklift_ros2.pfa"])
    out = capsys.readouterr()
    assert "never used" not in out.out and out.err == ""


def test_a_fragment_with_two_includers_is_checked_through_the_first_in_its_folder(tmp_path, monkeypatch, capsys):
    (tmp_path / "names.pfa").write_text("goal ping/0\n+start() >> [ ping() ]\n", encoding="utf-8")
    for name in ("b_agent.pfa", "a_agent.pfa"):
        (tmp_path / name).write_text('include "names.pfa"\nping() >> [ show("pong") ]\n', encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    assert main(["check", "names.pfa"]) == EXIT_OK  # alone: no plan achieves goal `ping`
    assert capsys.readouterr().err == "profeta: names.pfa: checked as included by a_agent.pfa\n"


def test_a_real_error_in_a_fragment_is_reported_at_its_place_with_the_caret(tmp_path, monkeypatch, capsys):
    _pair(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["check", "part.pfa"]) == EXIT_FINDINGS
    out = capsys.readouterr()
    assert out.out == (
        "part.pfa:2:27: error: unknown name `Y`\n"
        "    +ping(\"c\") >> [ show_line(Y) ]\n"
        "                              ^\n"
        "  hint: a variable is written in double quotes: \"Y\"\n"
        "1 error, 0 warnings\n"
    )
    assert out.err == "profeta: part.pfa: checked as included by main.pfa\n"


def test_a_fragment_nobody_includes_is_checked_alone_as_before(tmp_path, capsys):
    (tmp_path / "part.pfa").write_text(PART, encoding="utf-8")
    assert main(["check", str(tmp_path / "part.pfa")]) == EXIT_FINDINGS
    out = capsys.readouterr()
    assert out.err == ""
    assert out.out.count("unknown name `ping`") == 2 and "unknown name `Y`" in out.out


def test_a_program_that_is_also_included_is_checked_as_itself(tmp_path, capsys):
    # Clean alone: checked alone (what the includer adds is not its business).
    _pair(tmp_path, part='reactor ping/1\n+ping("X") >> [ show_line("X") ]\nbelieve ping("a")\n',
          main='include "part.pfa"\n')
    assert main(["check", str(tmp_path / "part.pfa")]) == EXIT_OK
    assert capsys.readouterr().err == ""
    # An error that is one alone and through the includer: alone wins the tie, no includer named.
    _pair(tmp_path, part='reactor ping/1\n+ping("X") >> [ show_line(Y) ]\nbelieve ping("a")\n',
          main='include "part.pfa"\n')
    assert main(["check", str(tmp_path / "part.pfa")]) == EXIT_FINDINGS
    out = capsys.readouterr()
    assert out.err == "" and "part.pfa:2:27: error: unknown name `Y`" in out.out


def test_json_says_which_includer_each_file_was_checked_through(tmp_path, capsys):
    _pair(tmp_path)
    part = str(tmp_path / "part.pfa")
    assert main(["check", "--format", "json", part, str(tmp_path / "main.pfa")]) == EXIT_FINDINGS
    payload = json.loads(capsys.readouterr().out)
    assert payload["included_by"] == {part: str(tmp_path / "main.pfa")}
    # Checking main.pfa finds part.pfa's error too: it is reported once.
    assert [(d["file"], d["line"], d["column"]) for d in payload["diagnostics"]] == [(part, 2, 27)]
    assert payload["errors"] == 1


def test_ignore_comments_in_a_fragment_still_silence(tmp_path, capsys):
    _pair(tmp_path, part='+ping("X") >> [ show_line("a") ]  # profeta: ignore[unused]\n')
    assert main(["check", "--werror", str(tmp_path / "part.pfa")]) == EXIT_OK
    assert "checked as included by" in capsys.readouterr().err
    _pair(tmp_path, part='+ping("X") >> [ show_line("a") ]\n')
    assert main(["check", "--werror", str(tmp_path / "part.pfa")]) == EXIT_FINDINGS
    assert 'variable "X" is bound here but never used' in capsys.readouterr().out


def test_includers_are_found_up_to_the_project_top_and_through_other_fragments(tmp_path):
    (tmp_path / "pyproject.toml").write_text("", encoding="utf-8")
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "part.pfa").write_text(PART, encoding="utf-8")
    (tmp_path / "lib" / "middle.pfa").write_text('include "part"\n', encoding="utf-8")  # ".pfa" left out
    (tmp_path / "app").mkdir()
    (tmp_path / "app" / "main.pfa").write_text(MAIN.replace('"part.pfa"', '"../lib/middle.pfa"'), encoding="utf-8")
    (tmp_path / "app" / "other.pfa").write_text('include "part.pfa"\n', encoding="utf-8")  # app/part.pfa: not it
    (tmp_path / ".hidden").mkdir()
    (tmp_path / ".hidden" / "x.pfa").write_text('include "../lib/part.pfa"\n', encoding="utf-8")
    part = str(tmp_path / "lib" / "part.pfa")
    assert includers(part) == [str(tmp_path / "lib" / "middle.pfa"), str(tmp_path / "app" / "main.pfa")]
    checked = check_file(part)
    assert checked.includer == str(tmp_path / "app" / "main.pfa")
    assert [(d.span.file, d.span.line, d.message) for d in checked.diagnostics] == [(part, 2, "unknown name `Y`")]


def test_an_unsaved_text_of_the_fragment_is_the_one_checked(tmp_path):
    _pair(tmp_path)
    checked = check_file(str(tmp_path / "part.pfa"), PART.replace("show_line(Y)", 'show_line("y")'))
    assert checked.includer == str(tmp_path / "main.pfa") and checked.diagnostics == []


def test_an_includer_that_does_not_parse_is_passed_over(tmp_path, capsys):
    _pair(tmp_path, main=MAIN + "+ping(\"a\" >> [\n")
    assert main(["check", str(tmp_path / "part.pfa")]) == EXIT_FINDINGS
    out = capsys.readouterr()
    assert out.err == "" and "unknown name `Y`" in out.out  # checked alone, as no includer can read it
