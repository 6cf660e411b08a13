"""``profeta run --trace`` and ``--trace-json``: golden files pin both formats.

Each ``tests/golden/trace/<name>.pfa`` runs with ``--trace --trace-json``;
its text trace (stderr) must equal ``<name>.trace.txt``, its JSON lines
``<name>.trace.jsonl`` and its output ``<name>.out``. Regenerate after an
intended change (then review the diff)::

    PROFETA_REGEN_GOLDEN=1 /work/venv/bin/pytest tests/test_trace.py
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from profeta_lang.cli import main
from profeta_lang.views.trace import TRACE_FORMAT_VERSION

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden" / "trace"
REGEN = os.environ.get("PROFETA_REGEN_GOLDEN") == "1"
CASES = sorted(p.stem for p in GOLDEN.glob("*.pfa"))


def _check(path: Path, actual: str) -> None:
    if REGEN:
        path.write_text(actual, encoding="utf-8")
    assert actual == path.read_text(encoding="utf-8"), f"{path.name} differs (PROFETA_REGEN_GOLDEN=1 to update)"


@pytest.mark.parametrize("name", CASES)
def test_trace_golden(name, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    json_path = tmp_path / "trace.jsonl"
    main(["run", f"tests/golden/trace/{name}.pfa", "--trace", "--trace-json", str(json_path)])
    out = capsys.readouterr()
    _check(GOLDEN / f"{name}.out", out.out)
    _check(GOLDEN / f"{name}.trace.txt", out.err)
    _check(GOLDEN / f"{name}.trace.jsonl", json_path.read_text(encoding="utf-8"))


def test_trace_json_is_one_object_per_event_with_cycle_and_time():
    lines = (GOLDEN / "kinds.trace.jsonl").read_text(encoding="utf-8").splitlines()
    records = [json.loads(line) for line in lines]
    assert all({"cycle", "time", "kind"} <= r.keys() for r in records)
    kinds = {r["kind"] for r in records}
    # The golden program exercises every kind of event but the rarest ones.
    assert kinds >= {"cycle", "input", "event", "plan", "no_plan", "step", "belief_added", "belief_replaced",
                     "belief_removed", "event_cancelled", "intentions_dropped", "stage", "failure", "warning", "halt"}
    cycles = [r["cycle"] for r in records]
    assert cycles == sorted(cycles)
    assert TRACE_FORMAT_VERSION == 1  # bump it (and docs/trace.md) when a field changes meaning


def test_trace_keeps_program_output_on_stdout(monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert main(["run", "tests/data/pfa/examples/hello.pfa", "--trace"]) == 0
    out = capsys.readouterr()
    assert out.out == "hello, world\n"
    assert "  plan  greet(\"Who\")  [tests/data/pfa/examples/hello.pfa:" in out.err
    assert "Who=\"world\"" in out.err


def test_trace_json_unwritable_file_is_one_line(monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(ROOT)
    code = main(["run", "tests/data/pfa/examples/hello.pfa", "--trace-json", str(tmp_path / "no" / "such" / "dir.jsonl")])
    err = capsys.readouterr().err
    assert code == 2
    assert "cannot write the trace" in err and "Traceback" not in err


def test_input_an_action_sends_is_marked_in_the_trace():
    from profeta_lang import Action, Belief, Engine, VirtualClock, defining
    from profeta_lang.core.trace import TraceKind
    from profeta_lang.views.trace import event_record, text_lines

    class seen(Belief):
        pass

    class tell(Action):
        def execute(self):
            self.engine.assert_belief(seen(self[0]))

    class start_it(Belief):
        pass

    engine = Engine(VirtualClock(), reporter=lambda d: None)
    inputs = []
    engine.add_observer(lambda ev: inputs.append(event_record(ev)) if ev.kind is TraceKind.INPUT else None)
    with defining(engine):
        +start_it() >> [tell(1)]
    engine.assert_belief(start_it())
    engine.run(stop_when_idle=True)
    assert [(r["atom"], r.get("source")) for r in inputs] == [("start_it()", None), ("seen(1)", "action")]
    assert text_lines(inputs[1])[0].endswith("seen(1) (sent by an action)")
