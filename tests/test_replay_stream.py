"""A recording is read as a stream (issue 30, item 11): what a replay holds at once is a cycle or two, never the
file, so a small compressed file that inflates to hundreds of megabytes cannot take the memory. Counted in
recorded items held, not measured in bytes."""

from __future__ import annotations

import gzip
import json

from profeta_lang import Engine, VirtualClock
from profeta_lang.pfa import compile_text
from profeta_lang.replay import RECORD_FORMAT, load_recording, prepare_replay, replay

CYCLES, PER_CYCLE = 3000, 20
PROGRAM = 'belief seen/1\nreactor tick/0\n+tick() >> [ show_line("tick") ]\n'


def _held(recording) -> int:
    """Recorded items held in memory (before streaming, the whole file was held in the tables)."""
    if hasattr(recording, "held"):
        return recording.held
    return sum(len(v) if isinstance(v, list) else 1
               for t in (recording.times, recording.inputs, recording.readings, recording.sent) for v in t.values())


def _bomb(path) -> None:
    """A gzip recording: CYCLES cycles of PER_CYCLE long, repetitive inputs (it compresses some 200 to 1)."""
    arg = "x" * 2000
    with gzip.open(path, "wt", encoding="utf-8") as out:
        out.write(json.dumps({"format": RECORD_FORMAT, "clock": "virtual"}) + "\n")
        for c in range(1, CYCLES + 1):
            out.write(json.dumps({"c": c, "t": c * 0.1}) + "\n")
            for _ in range(PER_CYCLE):
                out.write(json.dumps({"c": c, "input": "add", "name": "seen", "args": [arg], "kind": "belief"}) + "\n")
        out.write(json.dumps({"end": CYCLES, "outcome": "cycle_limit"}) + "\n")


def test_a_recording_is_replayed_holding_a_cycle_or_two_at_once(tmp_path, capsys):
    path = tmp_path / "bomb.rec.gz"
    _bomb(path)
    assert path.stat().st_size < CYCLES * PER_CYCLE * 2000 / 50  # it inflates more than 50 times
    recording = load_recording(str(path))
    assert recording.last_cycle == CYCLES and recording.outcome == "cycle_limit" and not recording.truncated
    assert _held(recording) == 0  # checked whole, nothing kept
    program = compile_text(PROGRAM, "p.pfa").program
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    prepare_replay(engine, program, recording, sensors=False)
    assert replay(engine, recording) is False and engine.cycle == CYCLES  # every cycle replayed
    assert recording.most_held <= 3 * (PER_CYCLE + 1)
    # What is held can be read again: a cycle let go of is read from the file's start.
    assert recording.inputs[1][0][:2] == ("add", "seen") and len(recording.inputs[CYCLES]) == PER_CYCLE
    assert recording.times[2] == 0.2 and 0 not in recording.times and CYCLES + 1 not in recording.inputs


def test_a_cycle_with_more_lines_than_a_replay_holds_is_refused(tmp_path, monkeypatch):
    from profeta_lang.replay import ReplayError, recording as module

    monkeypatch.setattr(module, "MAX_CYCLE_LINES", 5)
    path = tmp_path / "wide.rec"
    lines = [{"format": RECORD_FORMAT}, {"c": 1, "t": 0.0}] + [
        {"c": 1, "input": "add", "name": "seen", "args": [i], "kind": "belief"} for i in range(6)]
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    try:
        load_recording(str(path))
    except ReplayError as exc:
        assert exc.message == f"{path}:8: cycle 1 has more than 5 lines: more than a replay holds at once"
    else:
        raise AssertionError("a cycle wider than MAX_CYCLE_LINES was loaded")


def test_a_recording_changed_after_loading_is_refused_not_misread(tmp_path):
    from profeta_lang.replay import ReplayError

    path = tmp_path / "run.rec"
    lines = [{"format": RECORD_FORMAT}, {"c": 1, "t": 0.0}, {"c": 1, "input": "achieve", "name": "main", "args": []},
             {"end": 1}]
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    recording = load_recording(str(path))
    path.write_text("".join(json.dumps(line) + "\n" for line in lines[:2] + lines[3:]))  # its input gone
    try:
        recording.inputs.get(1)
    except ReplayError as exc:
        assert "changed since it was loaded" in exc.message
    else:
        raise AssertionError("a changed recording was read as the one checked")
