"""The inspector on a recording (profeta_lang/inspect/recorded.py): a ``--record`` file replayed, every cycle served."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from profeta_lang.inspect import inspect_recording
from profeta_lang.replay import ReplayError

ROOT = Path(__file__).resolve().parent.parent

COUNTER = """option virtual_time = True
belief c/1, done/1
+c("N") / (lambda: N < 5) >> [ "M = N + 1", -c("N"), +c("M") ]
+c("N") >> [ +done("N") ]
believe c(0)
"""


def _record(program: Path, rec: Path, env: dict | None = None) -> None:
    done = subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", str(program), "--record", str(rec),
                           "--until-idle"], capture_output=True, text=True, cwd=ROOT, timeout=120,
                          env={**os.environ, **(env or {})})
    assert done.returncode == 0, done.stderr


def test_a_recordings_inspector_gives_cycle_1_and_every_later_cycle(tmp_path):
    program, rec = tmp_path / "counter.pfa", tmp_path / "run.rec"
    program.write_text(COUNTER, encoding="utf-8")
    _record(program, rec)
    insp = inspect_recording(str(rec), str(program))
    ov = insp.overview()
    json.dumps(ov)
    assert ov["mode"] == "recording" and ov["paused"] is False and ov["ended"] is not None
    (agent,) = ov["agents"]
    assert agent["name"] == "counter" and agent["first_cycle"] <= 1 and agent["last_cycle"] >= 10
    first = insp.state("counter", 1)
    assert [b["text"] for b in first["beliefs"]] == ["c(1)"] and first["removed"] == ["c(0)"]
    assert first["decision"]["event"] == "+c(0)"
    last = insp.state("counter", agent["last_cycle"])
    assert [b["text"] for b in last["beliefs"]] == ["c(5)", "done(5)"]
    assert insp.step()["ok"] is False and "recording" in insp.step()["error"]
    assert insp.resume()["ok"] is False
    assert insp.command("counter", "+c(9)")["ok"] is False
    assert insp.static("counter")["files"][str(program)][0] == "option virtual_time = True"
    insp.close()


def test_a_bad_recording_is_a_replay_error_not_a_traceback(tmp_path):
    program, rec = tmp_path / "counter.pfa", tmp_path / "bad.rec"
    program.write_text(COUNTER, encoding="utf-8")
    rec.write_text("not a recording\n", encoding="utf-8")
    with pytest.raises(ReplayError) as caught:
        inspect_recording(str(rec), str(program))
    assert str(rec) in caught.value.message
    with pytest.raises(ReplayError):
        inspect_recording(str(rec), str(tmp_path / "missing.pfa"))


def test_the_forklift_recorded_then_inspected(tmp_path, monkeypatch):
    rec = tmp_path / "forklift.rec.gz"
    env = {"PROFETA_SCENARIO": "one_pallet"}
    _record(ROOT / "programs" / "forklift.pfa", rec, env)
    monkeypatch.setenv("PROFETA_SCENARIO", "one_pallet")
    monkeypatch.syspath_prepend(str(ROOT / "programs"))
    from warehouse.bindings import reset_world

    reset_world()
    insp = inspect_recording(str(rec), str(ROOT / "programs" / "forklift.pfa"))
    ov = insp.overview()
    assert ov["ended"] == "halted"
    (agent,) = ov["agents"]
    assert agent["halted"] and agent["first_cycle"] <= 1
    stages = {insp.state("forklift", c)["stage"] for c in range(1, agent["last_cycle"] + 1, 50)}
    assert {"area-scan", "to-depot"} <= stages
    chosen = [insp.state("forklift", c)["decision"] for c in range(1, agent["last_cycle"] + 1)]
    assert any(d and any(x["verdict"] == "other stage" for x in d["candidates"]) for d in chosen)
    reset_world()
    insp.close()
