"""Recordings are input from outside: a bad one is refused in plain words, a cut one replays its complete part.

``load_recording`` must either return a :class:`Recording` that replays
without raising, or raise :class:`ReplayError` naming the file (and the
line); nothing else, whatever the bytes. ``profeta run --replay`` on a bad
file exits 3 with ``FILE:LINE: ...`` and no traceback; on a recording cut
short it replays the complete cycles, warns, and exits 124.
"""

from __future__ import annotations

import gzip
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from profeta_lang import Engine, VirtualClock
from profeta_lang.cli import main
from profeta_lang.core.ir import BeliefKind
from profeta_lang.pfa import compile_file
from profeta_lang.replay import (
    RECORD_FORMAT,
    Recording,
    ReplayError,
    load_recording,
    prepare_replay,
    replay,
)

ROOT = Path(__file__).resolve().parent.parent
HELLO = ROOT / "programs" / "hello.pfa"
HEADER = json.dumps({"format": RECORD_FORMAT})

FUZZ = settings(max_examples=120, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def real(tmp_path_factory) -> bytes:
    """A real recording: the forklift's first 40 cycles (sensor readings, a goal, an end line)."""
    path = tmp_path_factory.mktemp("real") / "forklift.rec"
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        assert main(["run", "programs/forklift.pfa", "-q", "--max-cycles", "40", "--record", str(path)]) == 124
    finally:
        os.chdir(cwd)
    data = path.read_bytes()
    assert data.count(b'"sensor"') > 30 and b'"input":"achieve"' in data and b'"end":40' in data
    return data


@pytest.fixture(scope="module")
def hello():
    return compile_file(str(HELLO)).program


@pytest.fixture(scope="module")
def spot(tmp_path_factory) -> Path:
    """One directory for the files the properties write (each example overwrites them)."""
    return tmp_path_factory.mktemp("fuzz")


def _load_or_refuse(path: Path, program) -> Recording | None:
    """The property: a Recording that replays without raising, or a ReplayError naming the file."""
    try:
        rec = load_recording(str(path))
    except ReplayError as exc:
        assert exc.message.startswith(str(path)) or exc.message.startswith("cannot read"), exc.message
        assert "Traceback" not in exc.message
        return None
    assert isinstance(rec, Recording)
    assert sorted(rec.times) == list(range(1, rec.last_cycle + 1))  # every replayed cycle was recorded
    times = [rec.times[c] for c in sorted(rec.times)]
    assert times == sorted(times) and all(t == t and abs(t) != float("inf") for t in times)
    assert all(c <= rec.last_cycle for c in (*rec.inputs, *rec.readings))
    for items in rec.inputs.values():
        for op, name, args, kind in items:
            assert op in ("add", "del", "achieve") and isinstance(name, str) and type(args) is tuple
            assert kind is None or isinstance(kind, BeliefKind)
    for items in rec.readings.values():
        for sign, name, args, kind in items:
            assert sign in "+-" and isinstance(name, str) and type(args) is tuple and isinstance(kind, BeliefKind)
    engine = Engine(VirtualClock(), reporter=lambda d: None)
    prepare_replay(engine, program, rec, sensors=False)
    replay(engine, rec)  # whatever was let through, the engine takes it
    assert engine.cycle <= rec.last_cycle
    return rec


# ---------------------------------------------------------------- random content

_WORDS = ["c", "t", "input", "name", "args", "kind", "sensor", "changes", "unrecorded", "end", "outcome",
          "format", "tuple", "program", "clock", "source_sha1"]
_VALUES = ["add", "del", "achieve", "sense", "+", "-", "belief", "singleton", "reactor", "halted", "main",
           RECORD_FORMAT, "virtual", 0, 1, 2, 3, -1, 1.5]
_scalars = (st.none() | st.booleans() | st.integers(-3, 2**70) | st.floats() | st.text(max_size=4)
            | st.sampled_from(_VALUES))
_json = st.recursive(_scalars, lambda kids: st.lists(kids, max_size=4)
                     | st.dictionaries(st.sampled_from(_WORDS) | st.text(max_size=3), kids, max_size=5), max_leaves=16)


def _write(spot: Path, name: str, data: bytes) -> Path:
    path = spot / name
    path.write_bytes(data)
    return path


@FUZZ
@given(lines=st.lists(_json, max_size=8), header=st.booleans())
def test_random_json_lines_are_read_or_refused(spot, hello, lines, header):
    text = "".join(json.dumps(v) + "\n" for v in lines)
    _load_or_refuse(_write(spot, "json.rec", ((HEADER + "\n") if header else "").encode() + text.encode()), hello)


@FUZZ
@given(data=st.binary(max_size=300), header=st.booleans(), gz=st.booleans())
def test_random_bytes_are_read_or_refused(spot, hello, data, header, gz):
    data = (HEADER.encode() + b"\n" if header else b"") + data
    if gz:
        _load_or_refuse(_write(spot, "bytes.rec.gz", gzip.compress(data)), hello)
    _load_or_refuse(_write(spot, "bytes.rec", data), hello)
    _load_or_refuse(_write(spot, "bytes.gz", data), hello)


@FUZZ
@given(st.data())
def test_a_real_recording_with_one_value_changed_is_read_or_refused(spot, hello, real, data):
    lines = [json.loads(line) for line in real.decode().splitlines()]
    i = data.draw(st.integers(0, len(lines) - 1))
    obj = lines[i]
    action = data.draw(st.sampled_from(["replace", "drop", "insert", "swap", "new"]))
    if action == "new":  # a line of some kind for the cycle it is in, with random values
        line = data.draw(st.dictionaries(st.sampled_from(_WORDS), _json, max_size=4))
        line[data.draw(st.sampled_from(["input", "sensor", "unrecorded", "t", "end"]))] = data.draw(_json)
        line["c"] = lines[max(i - 1, 0)].get("c", 1)
        lines.insert(i, line)
    elif action == "replace":
        obj[data.draw(st.sampled_from(sorted(obj) + _WORDS))] = data.draw(_json)
    elif action == "drop":
        del obj[data.draw(st.sampled_from(sorted(obj)))]
    elif action == "insert":
        lines.insert(i, data.draw(_json))
    else:
        j = data.draw(st.integers(0, len(lines) - 1))
        lines[i], lines[j] = lines[j], lines[i]
    text = "".join(json.dumps(v) + "\n" for v in lines)
    _load_or_refuse(_write(spot, "changed.rec", text.encode()), hello)


def _agrees_with(full: Recording, part: Recording) -> None:
    """What a cut recording keeps is exactly the full recording's first cycles."""
    assert part.last_cycle <= full.last_cycle
    for c in range(1, part.last_cycle + 1):
        assert part.times[c] == full.times[c]
        assert part.inputs.get(c) == full.inputs.get(c)
        assert part.readings.get(c) == full.readings.get(c)


@FUZZ
@given(st.data())
def test_a_real_recording_cut_anywhere_replays_its_complete_cycles(spot, hello, real, data):
    full = load_recording(str(_write(spot, "full.rec", real)))
    header_end = real.index(b"\n") + 1
    cut = data.draw(st.integers(header_end, len(real) - 1))  # at least the final newline is lost
    gz = data.draw(st.booleans())
    path = _write(spot, "cut.rec.gz" if gz else "cut.rec", gzip.compress(real[:cut]) if gz else real[:cut])
    part = _load_or_refuse(path, hello)
    assert part is not None  # after the header, a cut file is never refused
    if cut < len(real) - 1:  # the end line (the last) was lost or cut
        assert part.truncated and any("cut short" in w for w in part.warnings)
        assert part.last_cycle < full.last_cycle
    _agrees_with(full, part)


@FUZZ
@given(st.data())
def test_a_gzip_stream_cut_or_damaged_is_read_or_refused(spot, hello, real, data):
    packed = gzip.compress(real)
    full = load_recording(str(_write(spot, "full.rec.gz", packed)))
    if data.draw(st.booleans()):
        part = _load_or_refuse(_write(spot, "cut.rec.gz", packed[:data.draw(st.integers(0, len(packed) - 1))]), hello)
        if part is not None:
            _agrees_with(full, part)
    else:
        damaged = bytearray(packed)
        for _ in range(data.draw(st.integers(1, 4))):
            damaged[data.draw(st.integers(0, len(damaged) - 1))] ^= data.draw(st.integers(1, 255))
        _load_or_refuse(_write(spot, "damaged.rec.gz", bytes(damaged)), hello)


# ---------------------------------------------------------------- the named cases of the issue

_GOOD_START = [HEADER, '{"c":1,"t":0.0}', '{"c":1,"input":"achieve","name":"main","args":[]}']

_BAD = {
    # name: (lines after the good start, the line at fault, words of the message)
    "missing_key": (['{"c":1}'], 4, "no known kind"),
    "list_line": (["[1, 2]"], 4, "must be a JSON object"),
    "string_time": (['{"c":2,"t":"soon"}'], 4, '"t" must be a time'),
    "time_back": (['{"c":2,"t":-1}'], 4, "the time goes back"),
    "nan_time": (['{"c":2,"t":NaN}'], 4, "finite number"),
    "cycle_gap": (['{"c":5,"t":1}'], 4, "cycles 2 to 4 are missing"),
    "cycle_again": (['{"c":1,"t":1}'], 4, "begins again"),
    "bool_cycle": (['{"c":true,"t":1}'], 4, "cycle number"),
    "unknown_op": (['{"c":1,"input":"explode","name":"x","args":[]}'], 4, '"input" must be one of'),
    "args_not_list": (['{"c":1,"input":"add","name":"x","args":"abc"}'], 4, '"args" must be a list'),
    "name_not_string": (['{"c":1,"input":"add","name":7,"args":[]}'], 4, '"name" must be a name'),
    "bad_kind": (['{"c":1,"input":"add","name":"x","args":[],"kind":"ghost"}'], 4, "belief kind"),
    "bad_change": (['{"c":1,"sensor":"S","changes":[["*","x",[],"belief"]]}'], 4, "sign"),
    "object_arg": (['{"c":1,"input":"add","name":"x","args":[{"a":1}]}'], 4, "an argument must be"),
    "deep_arg": (['{"c":1,"input":"add","name":"x","args":[' + "[" * 100 + "]" * 100 + "]}"], 4, "deep"),
    "after_end": (['{"end":1,"t":0}', '{"c":2,"t":1}'], 5, "after the end line"),
    "end_before": (['{"c":2,"t":1}', '{"end":1,"t":1}'], 5, "the end line says cycle 1"),
    "bad_outcome": (['{"end":1,"t":0,"outcome":["halted"]}'], 4, '"outcome" must be how the run ended'),
    "json_deep": (["[" * 100_000], 4, "nested too deep"),
    "huge_number": (['{"c":' + "9" * 5000 + ',"t":0}'], 4, "too many digits"),
    "not_json": (["{oops"], 4, "not a JSON line"),
}


@pytest.mark.parametrize("name", sorted(_BAD))
def test_a_bad_line_is_refused_with_its_number(tmp_path, name):
    lines, at, words = _BAD[name]
    path = tmp_path / f"{name}.rec"
    path.write_text("\n".join(_GOOD_START + lines) + "\n", encoding="utf-8")
    with pytest.raises(ReplayError) as caught:
        load_recording(str(path))
    assert caught.value.message.startswith(f"{path}:{at}: ")
    assert words in caught.value.message


def test_a_bad_header_invalid_utf8_and_an_endless_line_are_refused(tmp_path):
    cases = {
        "other.rec": (b'{"format": "profeta-record/9"}\n', ":1: ", "does not read"),
        "plain.rec": (b'{"c": 1, "t": 0}\n', ":1: ", "not a recording"),
        "latin1.rec": (HEADER.encode() + b'\n{"c":1,"t":0}\n{"c":1,"input":"add","name":"caf\xe9","args":[]}\n',
                       ":3: ", "not UTF-8"),
        "long.rec": (HEADER.encode() + b"\n" + b" " * (17 << 20), ":2: ", "longer than 16 MiB"),
        "fake.gz": (b"this is not compressed\n", ": ", "not gzip-compressed"),
        "empty.rec": (b"", ": ", "it is empty"),
    }
    for name, (data, at, words) in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(ReplayError) as caught:
            load_recording(str(path))
        assert caught.value.message.startswith(f"{path}{at}") and words in caught.value.message, caught.value.message


def test_the_device_of_zeros_is_one_overlong_line():
    if not os.path.exists("/dev/zero"):
        pytest.skip("no /dev/zero here")
    with pytest.raises(ReplayError, match="/dev/zero:1: the line is longer than 16 MiB"):
        load_recording("/dev/zero")


def test_an_end_far_beyond_the_recorded_cycles_is_clamped(tmp_path):
    path = tmp_path / "far.rec"
    path.write_text("\n".join(_GOOD_START + ['{"end":1000000000000,"t":0}']) + "\n", encoding="utf-8")
    rec = load_recording(str(path))
    assert rec.last_cycle == 1 and not rec.truncated
    assert rec.warnings == [f"{path}:4: the end line says cycle 1000000000000, but the recording stops at cycle 1: "
                            "replaying only the 1 recorded cycle"]


def test_an_outcome_this_version_does_not_know_is_a_warning(tmp_path):
    path = tmp_path / "newer.rec"
    path.write_text("\n".join(_GOOD_START + ['{"end":1,"t":0,"outcome":"teleported"}']) + "\n", encoding="utf-8")
    rec = load_recording(str(path))
    assert rec.outcome is None and rec.last_cycle == 1 and not rec.truncated
    assert rec.warnings == [f'{path}:4: the recorded run ended in a way this version does not know (the string '
                            '"teleported"); the replay ends with status 0']


def test_a_recording_without_its_end_line_keeps_only_its_complete_cycles(tmp_path):
    path = tmp_path / "noend.rec"
    path.write_text("\n".join(_GOOD_START + ['{"c":2,"t":0.5}', '{"c":2,"input":"add","name":"x","args":[1]}'])
                    + "\n", encoding="utf-8")
    rec = load_recording(str(path))
    assert rec.truncated and rec.last_cycle == 1
    assert rec.inputs == {1: [("achieve", "main", (), None)]} and 2 not in rec.times
    assert rec.warnings == [f"{path}: the recording is cut short (it has no end line): replaying 1 complete cycle; "
                            "cycle 2, the last, may be incomplete and is not replayed"]


def test_a_last_line_cut_mid_way_is_a_cut_not_an_error(tmp_path):
    path = tmp_path / "midway.rec"
    path.write_bytes(("\n".join(_GOOD_START + ['{"c":2,"t":0.5}']) + '\n{"c":2,"inp').encode())
    rec = load_recording(str(path))
    assert rec.truncated and rec.last_cycle == 1
    assert "line 5 is cut mid-way" in rec.warnings[0]
    path.write_bytes(("\n".join(_GOOD_START + ['{"c":2,"t":0.5}']) + '\n{"c":2,"inp\n').encode())
    with pytest.raises(ReplayError, match=":5: not a JSON line"):  # a whole line: not a cut, a bad line
        load_recording(str(path))


def test_a_gzip_trailer_cut_off_loses_nothing(tmp_path):
    path = tmp_path / "trailer.rec.gz"
    path.write_bytes(gzip.compress(("\n".join(_GOOD_START + ['{"end":1,"t":0}']) + "\n").encode())[:-8])
    rec = load_recording(str(path))
    assert not rec.truncated and rec.last_cycle == 1 and rec.outcome is None
    assert rec.warnings == [f"{path}: the compressed data stops early, but after the end line: nothing is missing"]


# ---------------------------------------------------------------- the command


def _replay(recording: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "profeta_lang.cli", "run", str(HELLO), "--replay", str(recording)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


_COMMAND_CASES = {
    "missing_key.rec": ("\n".join(_GOOD_START + ['{"c":1}']) + "\n", ":4: "),
    "string_time.rec": ("\n".join(_GOOD_START + ['{"c":2,"t":"soon"}']) + "\n", ":4: "),
    "deep.rec": ("\n".join(_GOOD_START + ["[" * 100_000]) + "\n", ":4: "),
    "bad_utf8.rec": (HEADER.encode() + b"\n\xff\xfe\xfd\n", ":2: "),
    "fake.rec.gz": (b"\x1f\x8b but not really compressed", ":1: "),
}


@pytest.mark.parametrize("name", sorted(_COMMAND_CASES))
def test_profeta_run_refuses_a_bad_recording_in_one_line(tmp_path, name):
    data, at = _COMMAND_CASES[name]
    path = tmp_path / name
    path.write_bytes(data if isinstance(data, bytes) else data.encode())
    done = _replay(path)
    assert done.returncode == 3, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.startswith(f"profeta: {path}{at}") and done.stderr.count("\n") == 1, done.stderr
    assert done.stdout == ""  # refused before the program ran


def test_profeta_run_replays_a_cut_recording_and_says_so(tmp_path):
    path = tmp_path / "cut.rec"
    path.write_bytes(("\n".join(_GOOD_START + ['{"c":2,"t":0.5}', '{"end":2,"t":0.5,"outcome":"halted"}'])
                      + "\n").encode()[:-20])
    done = _replay(path)
    assert "Traceback" not in done.stderr
    assert f"profeta: warning: {path}: the recording is cut short (line 5 is cut mid-way)" in done.stderr
    assert done.stdout == "Hello world\n" and done.returncode == 0  # cycle 1 is complete: it replays, and halts


def test_profeta_run_replays_only_the_recorded_cycles_of_a_far_end(tmp_path):
    path = tmp_path / "far.rec"
    path.write_text("\n".join([HEADER, '{"c":1,"t":0.0}', '{"end":1000000000000,"t":0}']) + "\n", encoding="utf-8")
    done = _replay(path)  # the program never halts: the replay must stop after the one recorded cycle
    assert done.returncode == 0 and "Traceback" not in done.stderr
    assert "warning: " in done.stderr and "replaying only the 1 recorded cycle" in done.stderr
    assert "the recording ends after cycle 1" in done.stderr
