"""``profeta graph``: the stage diagram as Mermaid and Graphviz DOT, against golden files.

Cases: ``programs/forklift.pfa`` and every ``tests/golden/graph/*.pfa``;
expected ``tests/golden/graph/<name>.mmd`` and ``<name>.dot``. Regenerate::

    PROFETA_REGEN_GOLDEN=1 /work/venv/bin/pytest tests/test_graph.py
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from profeta_lang.cli import main
from profeta_lang.pfa import load_program
from profeta_lang.views.graph import ANY, UNKNOWN, stage_graph

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "graph"
REGEN = os.environ.get("PROFETA_REGEN_GOLDEN") == "1"
CASES = {"forklift": "programs/forklift.pfa", **{p.stem: f"tests/golden/graph/{p.name}" for p in sorted(GOLDEN.glob("*.pfa"))}}


def _check(path: Path, actual: str) -> None:
    if REGEN:
        path.write_text(actual, encoding="utf-8")
    assert actual == path.read_text(encoding="utf-8"), f"{path.name} differs (PROFETA_REGEN_GOLDEN=1 to update)"


@pytest.mark.parametrize("name", sorted(CASES))
def test_graph_golden(name, monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(ROOT)
    assert main(["graph", CASES[name]]) == 0
    _check(GOLDEN / f"{name}.mmd", capsys.readouterr().out)
    assert main(["graph", CASES[name], "--format", "dot"]) == 0
    dot = capsys.readouterr().out
    _check(GOLDEN / f"{name}.dot", dot)
    # -o infers the format from the extension; twice writes both
    assert main(["graph", CASES[name], "-o", str(tmp_path / "g.dot"), "-o", str(tmp_path / "g.mmd")]) == 0
    assert (tmp_path / "g.dot").read_text(encoding="utf-8") == dot
    assert (tmp_path / "g.mmd").read_text(encoding="utf-8") == (GOLDEN / f"{name}.mmd").read_text(encoding="utf-8")


def test_forklift_stages_and_transitions():
    g = stage_graph(load_program(str(ROOT / "programs" / "forklift.pfa")))
    assert g.nodes == (ANY, "area-scan", "pick", "to-depot", "to-parking")
    edges = {(e.source, e.target) for e in g.edges}
    assert edges == {(ANY, "area-scan"), ("area-scan", "pick"), ("area-scan", "to-parking"),
                     ("pick", "to-depot"), ("to-depot", "area-scan")}


def test_variable_stage_goes_to_unknown():
    g = stage_graph(load_program(str(GOLDEN / "loop.pfa")))
    assert any(e.target == UNKNOWN and e.label == 'go("S")' for e in g.edges)


def test_graph_of_a_broken_program_is_an_error_not_a_traceback(tmp_path, capsys):
    bad = tmp_path / "bad.pfa"
    bad.write_text("goal g/0\ng() >> [ nope() ]\n", encoding="utf-8")
    assert main(["graph", str(bad)]) == 3
    err = capsys.readouterr().err
    assert "bad.pfa:2:10: error: unknown name `nope`" in err and "Traceback" not in err
