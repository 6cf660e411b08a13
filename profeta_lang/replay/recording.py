"""A recording read back: its format, :class:`Recording`, and :func:`load_recording`, which checks it.

A recording comes from outside, so :func:`load_recording` checks every line
as it decodes it and refuses a bad one with :class:`ReplayError`
(``file:line: ...`` in plain words); a recording cut short loads with
``Recording.truncated`` set and a warning, and keeps its complete cycles.
"""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

from ..core.errors import ProfetaError
from ..core.ir import BeliefKind
from ..core.messages import Message, MessageError
from ..engine.machine import RunResult

__all__ = ["RECORD_FORMAT", "MAX_LINE_BYTES", "Recording", "ReplayError", "load_recording"]

#: The ``format`` of a recording's header line.
RECORD_FORMAT = "profeta-record/1"


class ReplayError(ProfetaError):
    """A recording that cannot be read or replayed."""


# ---------------------------------------------------------------- loading
#
# A recording comes from outside (another machine, a crashed run, a hand
# edit): every value is checked here, where it is decoded, so that replaying
# never meets a value it cannot use and a bad file is one plain line naming
# the line at fault.

#: The longest line a recording may hold; a longer one (or ``/dev/zero``) is an error naming it.
MAX_LINE_BYTES = 16 * 1024 * 1024

#: How deep argument values may nest (lists or tuples inside lists or tuples).
MAX_DEPTH = 64

_GZIP_MAGIC = b"\x1f\x8b"
_SCALARS = (str, int, float, bool, type(None))
_BELIEF_KINDS = {k.value: k for k in BeliefKind}
_OUTCOMES = frozenset(r.value for r in RunResult)
_INPUT_OPS = ("add", "del", "achieve", "sense", "message")


@dataclasses.dataclass
class Recording:
    """A recording read back and checked: header, cycle times, inputs and sensor readings by cycle.

    ``inputs[c]`` holds ``(op, name, args, kind)`` with ``op`` one of ``add``,
    ``del``, ``achieve`` (an AsyncSensor's queued reading is kept as the
    ``add``/``del`` it amounts to); ``readings[c]`` holds ``(sign, name,
    args, kind)`` with ``sign`` ``+`` or ``-``. Arguments are decoded (tuples
    are tuples again), kinds are :class:`~profeta_lang.core.ir.BeliefKind`.
    """

    header: dict
    times: dict[int, float]
    inputs: dict[int, list[tuple]]
    readings: dict[int, list[tuple]]
    last_cycle: int
    """The last cycle to replay: every cycle from 1 to it was recorded."""
    unrecorded: int = 0
    outcome: str | None = None
    """How the recorded run ended (``halted``, ``cycle_limit``, ``time_limit``, ...), when known."""
    truncated: bool = False
    """The file was cut short (no end line, compressed data ending early, a last line cut mid-way):
    only its complete cycles are kept."""
    warnings: list[str] = dataclasses.field(default_factory=list)
    """What was odd but not fatal, as ``FILE[:LINE]: ...`` sentences (``profeta run`` prints them)."""
    sent: dict[int, list[tuple]] = dataclasses.field(default_factory=dict)
    """The messages the agent sent, by cycle: ``(Message, delivered)`` (R23); a replay checks its own against them."""
    outputs: dict[int, list[tuple]] = dataclasses.field(default_factory=dict)
    """What else it sent out, by cycle: ``(via, op, to, name, args)`` (a ROS 2 publish, call or goal); checked too."""


class _Bad(Exception):
    """A value that does not belong in a recording (the loader adds ``file:line``)."""


def _what(value: Any) -> str:
    """A JSON value in plain words, short whatever its size (for messages)."""
    if value is None:
        return "null"
    if value is True or value is False:
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        text = repr(value)
        return f"the number {text if len(text) <= 24 else text[:20] + '...'}"
    if isinstance(value, str):
        return "the string " + json.dumps(value if len(value) <= 30 else value[:30] + "...")
    return "a list" if isinstance(value, list) else "an object"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _decode(value: Any, depth: int = 0) -> Any:
    """A recorded argument as the engine takes it; :class:`_Bad` when it is not one."""
    if isinstance(value, _SCALARS):
        return value
    if depth >= MAX_DEPTH:
        raise _Bad(f"an argument nests lists or tuples more than {MAX_DEPTH} deep")
    if type(value) is list:
        return [_decode(v, depth + 1) for v in value]
    if type(value) is dict and len(value) == 1 and type(value.get("tuple")) is list:
        return tuple(_decode(v, depth + 1) for v in value["tuple"])
    raise _Bad('an argument must be a string, number, boolean, null, list or {"tuple": [...]}, '
               f"not {_what(value)}")


def _args(value: Any) -> tuple:
    if type(value) is not list:
        raise _Bad(f'"args" must be a list of arguments, not {_what(value)}')
    return tuple(v if isinstance(v, _SCALARS) else _decode(v, 1) for v in value)


def _name(value: Any, key: str = "name") -> str:
    if type(value) is not str or not value:
        raise _Bad(f'"{key}" must be a name (a non-empty string), not {_what(value)}')
    return value


def _belief_kind(value: Any) -> BeliefKind:
    kind = _BELIEF_KINDS.get(value) if type(value) is str else None
    if kind is None:
        raise _Bad(f'a belief kind must be one of {", ".join(map(json.dumps, _BELIEF_KINDS))}, not {_what(value)}')
    return kind


def _read_changes(value: Any) -> list[tuple]:
    """A sensor's ``changes``: ``[[sign, name, args, kind], ...]``."""
    if type(value) is not list:
        raise _Bad(f'"changes" must be a list, not {_what(value)}')
    out = []
    for item in value:
        if type(item) is not list or len(item) != 4:
            raise _Bad(f'each of "changes" must be a list [sign, name, args, kind], not {_what(item)}'
                       + (f" of {len(item)}" if type(item) is list else ""))
        sign, name, args, kind = item
        if sign != "+" and sign != "-":
            raise _Bad(f'a change\'s sign must be "+" or "-", not {_what(sign)}')
        out.append((sign, _name(name), _args(args), _belief_kind(kind)))
    return out


def _message(value: Any) -> Message:
    """A recorded message (R23), checked as a transport checks one."""
    try:
        return Message.from_json(value)
    except MessageError as exc:
        raise _Bad(f"not a message: {exc}") from None


def _time(value: Any, after: float) -> float:
    if type(value) not in (int, float) or not math.isfinite(value):
        raise _Bad(f'"t" must be a time in seconds (a finite number), not {_what(value)}')
    if value < after:
        raise _Bad(f"the time goes back: {value!r} after {after!r}")
    return float(value)


def _cycle_number(value: Any, key: str, least: int = 1) -> int:
    if type(value) is not int or value < least:
        raise _Bad(f'"{key}" must be a cycle number (a whole number from {least} on), not {_what(value)}')
    return value


class _Loader:
    """Checks a recording line by line and builds its :class:`Recording`."""

    def __init__(self, path: str):
        self.path = path
        self.header: dict | None = None
        self.times: dict[int, float] = {}
        self.inputs: dict[int, list[tuple]] = {}
        self.sent: dict[int, list[tuple]] = {}
        self.outputs: dict[int, list[tuple]] = {}
        self.readings: dict[int, list[tuple]] = {}
        self.cycle = 0  # the cycle the lines are at
        self.time = -math.inf
        self.end_line = 0  # the line number of the end line, once read
        self.last = 0
        self.unrecorded = 0
        self.outcome: str | None = None
        self.warnings: list[str] = []

    def feed(self, n: int, obj: Any) -> None:
        """Check and take line ``n`` (parsed JSON); :class:`_Bad` when it does not belong."""
        if type(obj) is not dict:
            raise _Bad(f"a recording line must be a JSON object {{...}}, not {_what(obj)}")
        if self.header is None:
            self._header(obj)
        elif self.end_line:
            raise _Bad(f"a line after the end line (line {self.end_line})")
        elif "c" in obj:
            self._cycle_line(obj)
        elif "end" in obj:
            self._end(n, obj)
        else:
            raise _Bad('a line with neither a cycle number ("c") nor "end"')

    def _header(self, obj: dict) -> None:
        fmt = obj.get("format")
        if fmt != RECORD_FORMAT:
            if type(fmt) is str and fmt.startswith("profeta-record/"):
                raise _Bad(f"a recording in format {fmt!r}, which this version does not read ({RECORD_FORMAT!r})")
            raise _Bad(f"not a recording (expected a first line with format {RECORD_FORMAT!r})")
        for key in ("program", "source_sha1"):
            if obj.get(key) is not None and type(obj[key]) is not str:
                raise _Bad(f'the header\'s "{key}" must be a string, not {_what(obj[key])}')
        if obj.get("clock") not in (None, "virtual", "real"):
            raise _Bad(f'the header\'s "clock" must be "virtual" or "real", not {_what(obj["clock"])}')
        self.header = obj

    def _cycle_line(self, obj: dict) -> None:
        c = _cycle_number(obj["c"], "c")
        if "t" in obj:  # a cycle begins
            if c != self.cycle + 1:
                if c <= self.cycle:
                    raise _Bad(f"cycle {c} begins again after cycle {self.cycle}: cycle numbers must increase")
                missing = f"cycle {c - 1} is" if c == self.cycle + 2 else f"cycles {self.cycle + 1} to {c - 1} are"
                raise _Bad(f"cycle {c} follows cycle {self.cycle}: {missing} missing")
            self.time = self.times[c] = _time(obj["t"], self.time)
            self.cycle = c
            return
        if not ("input" in obj or "sensor" in obj or "unrecorded" in obj or "sent" in obj or "out" in obj):
            raise _Bad('a line of no known kind: besides "c" it needs "t" (a cycle begins), "input", "sensor" '
                       'or "unrecorded"')
        if c != self.cycle:
            now = f"at cycle {self.cycle}" if self.cycle else "before the line that begins cycle 1"
            raise _Bad(f"a line for cycle {c}, but the recording is {now}")
        if "input" in obj:
            self._input(c, obj)
        elif "sent" in obj:
            delivered = obj.get("delivered", True)
            if type(delivered) is not bool:
                raise _Bad(f'"delivered" must be true or false, not {_what(delivered)}')
            self.sent.setdefault(c, []).append((_message(obj["sent"]), delivered))
        elif "out" in obj:
            self.outputs.setdefault(c, []).append((_name(obj.get("via"), "via"), _name(obj["out"], "out"),
                                                   _name(obj.get("to"), "to"), _name(obj.get("name")),
                                                   _args(obj.get("args"))))
        elif "sensor" in obj:
            _name(obj["sensor"], "sensor")
            self.readings.setdefault(c, []).extend(_read_changes(obj.get("changes")))
        else:
            if type(obj["unrecorded"]) is not str:
                raise _Bad(f'"unrecorded" must be a message (a string), not {_what(obj["unrecorded"])}')
            self.unrecorded += 1

    def _input(self, c: int, obj: dict) -> None:
        op = obj["input"]
        if type(op) is not str or op not in _INPUT_OPS:
            raise _Bad(f'"input" must be one of {", ".join(map(json.dumps, _INPUT_OPS))}, not {_what(op)}')
        queue = self.inputs.setdefault(c, [])
        if op == "message":  # a message from a peer (R23)
            queue.append(("message", _message(obj.get("message")), (), None))
            return
        if op == "sense":  # an AsyncSensor's reading, applied with the input: as asserts and retracts
            _name(obj.get("sensor"), "sensor")
            for sign, name, args, kind in _read_changes(obj.get("changes")):
                queue.append(("add" if sign == "+" else "del", name, args, kind))
            return
        kind = obj.get("kind")
        queue.append((op, _name(obj.get("name")), _args(obj.get("args")), None if kind is None else _belief_kind(kind)))

    def _end(self, n: int, obj: dict) -> None:
        end = _cycle_number(obj["end"], "end", least=0)
        if end < self.cycle:
            raise _Bad(f"the end line says cycle {end}, but cycle {self.cycle} was recorded")
        if "t" in obj:
            _time(obj["t"], self.time)
        outcome = obj.get("outcome")
        if outcome is not None and type(outcome) is not str:
            raise _Bad(f'"outcome" must be how the run ended (a string such as "halted"), not {_what(outcome)}')
        if outcome is not None and outcome not in _OUTCOMES:  # from a newer version, maybe: not fatal
            self.warnings.append(f"{self.path}:{n}: the recorded run ended in a way this version does not "
                                 f"know ({_what(outcome)}); the replay ends with status 0")
            outcome = None
        if end > self.cycle:
            self.warnings.append(f"{self.path}:{n}: the end line says cycle {end}, but the recording stops at "
                                 f"cycle {self.cycle}: replaying only the {_plural(self.cycle, 'recorded cycle')}")
        self.end_line = n
        self.outcome = outcome

    def finish(self, cut: str | None) -> Recording:
        """The recording; ``cut`` says how the file ended early, when it did."""
        if self.header is None:
            raise ReplayError(f"{self.path}: not a recording: " + (cut or "it is empty"), None)
        last = self.cycle
        truncated = not self.end_line
        if truncated:
            # The last cycle's lines may be missing (readings, input): leave it out rather
            # than replay a cycle that did not happen that way.
            last = max(self.cycle - 1, 0)
            for table in (self.times, self.inputs, self.readings, self.sent, self.outputs):
                table.pop(self.cycle, None)
            left_out = f"; cycle {self.cycle}, the last, may be incomplete and is not replayed" if self.cycle else ""
            self.warnings.append(f"{self.path}: the recording is cut short ({cut or 'it has no end line'}): "
                                 f"replaying {_plural(last, 'complete cycle') if last else 'nothing'}{left_out}")
        elif cut:
            # Only the compressed stream can end early past the end line (its trailer is cut).
            self.warnings.append(f"{self.path}: the compressed data stops early, but after the end line: "
                                 "nothing is missing")
        return Recording(self.header, self.times, self.inputs, self.readings, last, self.unrecorded,
                         self.outcome, truncated, self.warnings, self.sent, self.outputs)


def _json_problem(exc: ValueError) -> str:
    if isinstance(exc, json.JSONDecodeError):
        return f"not a JSON line ({exc.msg} at column {exc.colno})"
    return "a number with too many digits"  # the one other ValueError of json.loads


def load_recording(path: str) -> Recording:
    """Read and check a recording.

    Raises :class:`ReplayError` with ``file:line: ...`` in plain words when it
    is not one (or cannot be read). A recording cut short (no end line, a
    compressed stream ending early, a last line cut mid-way) loads with
    ``truncated`` set and a warning: its complete cycles replay.
    """
    import gzip
    import zlib

    loader = _Loader(path)
    cut: str | None = None
    n = 0
    try:
        raw = open(path, "rb")
    except OSError as exc:
        raise ReplayError(f"cannot read the recording {path}: {exc.strerror or exc}", None) from None
    try:
        with raw:
            compressed = raw.peek(2)[:2] == _GZIP_MAGIC
            if not compressed and path.endswith(".gz"):
                raise ReplayError(f"{path}: not gzip-compressed, although its name ends in .gz", None)
            with gzip.GzipFile(fileobj=raw, mode="rb") if compressed else raw as stream:
                while True:
                    try:
                        line = stream.readline(MAX_LINE_BYTES + 1)
                    except EOFError:  # gzip: the data stops before the end-of-stream marker
                        cut = f"the compressed data stops early, after line {n}" if n else \
                            "the compressed data stops before its first line"
                        break
                    except (gzip.BadGzipFile, zlib.error):
                        raise ReplayError(f"{path}:{n + 1}: the compressed data is damaged from this line on", None) from None
                    if not line:
                        break
                    n += 1
                    whole = line.endswith(b"\n")
                    body = line[:-1] if whole else line
                    if len(body) > MAX_LINE_BYTES:
                        raise ReplayError(f"{path}:{n}: the line is longer than {MAX_LINE_BYTES >> 20} MiB: "
                                          "not a recording line", None)
                    # A last line without its newline that does not read is one cut mid-way.
                    partial = not whole and loader.header is not None and not loader.end_line
                    try:
                        text = body.decode("utf-8")
                    except UnicodeDecodeError as exc:
                        if partial:
                            cut = f"line {n} is cut mid-way"
                            break
                        raise ReplayError(f"{path}:{n}: not UTF-8 text (the byte 0x{body[exc.start]:02x} at "
                                          f"byte {exc.start + 1} of the line)", None) from None
                    if n == 1 and text.startswith("\ufeff"):  # a byte-order mark an editor may add
                        text = text[1:]
                    if not text.strip():
                        continue
                    try:
                        obj = json.loads(text)
                    except RecursionError:
                        raise ReplayError(f"{path}:{n}: not a recording line (JSON nested too deep to read)", None) from None
                    except ValueError as exc:
                        if partial:
                            cut = f"line {n} is cut mid-way"
                            break
                        raise ReplayError(f"{path}:{n}: {_json_problem(exc)}", None) from None
                    try:
                        loader.feed(n, obj)
                    except _Bad as exc:
                        raise ReplayError(f"{path}:{n}: {exc}", None) from None
    except OSError as exc:  # a read error of the device, not of the format
        raise ReplayError(f"{path}:{n + 1}: cannot read the recording: {exc.strerror or exc}", None) from None
    return loader.finish(cut)
