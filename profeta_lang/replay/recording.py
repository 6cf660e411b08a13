"""A recording read back: its format, :class:`Recording`, and :func:`load_recording`, which checks it.

A recording comes from outside, so :func:`load_recording` checks every line
as it decodes it and refuses a bad one with :class:`ReplayError`
(``file:line: ...`` in plain words); a recording cut short loads with
``Recording.truncated`` set and a warning, and keeps its complete cycles.

A recording is read as a stream, twice: once by :func:`load_recording`, to
check every line before anything replays (keeping only what it says of the
whole: header, last cycle, outcome, warnings), then while it replays, a
cycle at a time (:class:`_Window`): what is held at once is the cycles being
replayed, never the file (a small compressed file may inflate to hundreds
of megabytes).
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Iterator, Mapping
from typing import Any

from ..core.errors import ProfetaError
from ..engine.machine import RunResult
from .values import _args, _Bad, _belief_kind, _cycle_number, _message, _name, _plural, _read_changes, _time, _what

__all__ = ["RECORD_FORMAT", "MAX_LINE_BYTES", "MAX_CYCLE_LINES", "Recording", "ReplayError", "load_recording"]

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

#: The most lines one cycle may have: a replay holds a cycle's lines at once (an engine's input queue holds 100,000).
MAX_CYCLE_LINES = 1_000_000

_GZIP_MAGIC = b"\x1f\x8b"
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
    times: Mapping[int, float]
    inputs: Mapping[int, list[tuple]]
    readings: Mapping[int, list[tuple]]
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
    sent: Mapping[int, list[tuple]] = dataclasses.field(default_factory=dict)
    """The messages the agent sent, by cycle: ``(Message, delivered)`` (R23); a replay checks its own against them."""
    outputs: Mapping[int, list[tuple]] = dataclasses.field(default_factory=dict)
    """What else it sent out, by cycle: ``(via, op, to, name, args)`` (a ROS 2 publish, call or goal); checked too."""
    window: Any = dataclasses.field(default=None, repr=False, compare=False)
    """Reads the cycles as they are asked for (the tables above read through it); None: all held."""

    @property
    def held(self) -> int:
        """How many recorded items (cycle times, inputs, readings, sent messages and outputs) are held in memory now."""
        return self.window.held if self.window is not None else _count(self.times, self.inputs, self.readings, self.sent, self.outputs)

    @property
    def most_held(self) -> int:
        """The most recorded items held at once since the recording was loaded."""
        return self.window.most_held if self.window is not None else self.held


def _count(*tables: Mapping) -> int:
    return sum(len(v) if isinstance(v, list) else 1 for table in tables for v in table.values())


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
        self.cycle_lines = 0  # lines of the cycle being read
        self.stream = True  # the file can be read again (not a pipe): its cycles are let go of once checked

    @property
    def tables(self) -> tuple[dict, ...]:
        return self.times, self.inputs, self.readings, self.sent, self.outputs

    def forget_before(self, cycle: int) -> None:
        """Let go of what was read for the cycles before ``cycle``."""
        for table in self.tables:
            for c in [c for c in table if c < cycle]:
                del table[c]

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
            self.cycle, self.cycle_lines = c, 0
            return
        self.cycle_lines += 1
        if self.cycle_lines > MAX_CYCLE_LINES:
            raise _Bad(f"cycle {c} has more than {MAX_CYCLE_LINES:,} lines: more than a replay holds at once")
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
        if not self.stream:  # read once only (a pipe): what was kept is all of it
            return Recording(self.header, self.times, self.inputs, self.readings, last, self.unrecorded,
                             self.outcome, truncated, self.warnings, self.sent, self.outputs)
        window = _Window(self.path, last)
        return Recording(self.header, _Table(window, 0), _Table(window, 1), _Table(window, 2), last, self.unrecorded,
                         self.outcome, truncated, self.warnings, _Table(window, 3), _Table(window, 4), window)


class _Window:
    """The cycles of a recording around the one being replayed, read from the file as they are asked for.

    Asking for cycle ``c`` reads on to its end and lets go of the cycles
    before ``c - 1``; asking for one already let go of reads the file again
    from its start (an inspector going back). The file was checked whole by
    :func:`load_recording`; one changed since is refused as it is read.
    """

    def __init__(self, path: str, last: int):
        self.path, self.last = path, last
        self.loader: _Loader | None = None
        self._lines: Iterator[None] | None = None
        self._done = True
        self.first = 1  # the oldest cycle still held
        self.most_held = 0
        self._stamp = _stamp(path)  # as checked: a file changed since is not read as if it were the same

    @property
    def held(self) -> int:
        return _count(*self.loader.tables) if self.loader is not None else 0

    def table(self, which: int, cycle: int) -> dict:
        """The table ``which`` (times, inputs, readings, sent, outputs) with cycle ``cycle`` read whole."""
        if self.loader is None or cycle < self.first:
            self._restart()
        loader = self.loader
        while not self._done and loader.cycle <= cycle:
            try:
                next(self._lines)
            except StopIteration:
                self._done = True
            except _Bad as exc:
                raise ReplayError(f"{self.path}: the recording changed since it was loaded: {exc}", None) from None
        if cycle - 1 > self.first:
            self.first = cycle - 1
            loader.forget_before(self.first)
        self.most_held = max(self.most_held, self.held)
        return loader.tables[which]

    def _restart(self) -> None:
        if self._lines is not None:
            self._lines.close()
        if _stamp(self.path) != self._stamp:
            raise ReplayError(f"{self.path}: the recording changed since it was loaded: load it again", None)
        self.loader = _Loader(self.path)
        self._lines = _read(self.path, self.loader)
        self._done, self.first = False, 1


def _stamp(path: str) -> tuple | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_size, st.st_mtime_ns


class _Table(Mapping):
    """One of a recording's tables by cycle (times, inputs, readings, sent, outputs), read through its :class:`_Window`."""

    def __init__(self, window: _Window, which: int):
        self._window, self._which = window, which

    def __getitem__(self, cycle: int) -> Any:
        if type(cycle) is not int or not 1 <= cycle <= self._window.last:
            raise KeyError(cycle)
        return self._window.table(self._which, cycle)[cycle]

    def __iter__(self) -> Iterator[int]:
        return (c for c in range(1, self._window.last + 1) if c in self)

    def __contains__(self, cycle: object) -> bool:
        try:
            self[cycle]  # type: ignore[index]
        except KeyError:
            return False
        return True

    def __len__(self) -> int:
        return sum(1 for _ in self)


def _json_problem(exc: ValueError) -> str:
    if isinstance(exc, json.JSONDecodeError):
        return f"not a JSON line ({exc.msg} at column {exc.colno})"
    return "a number with too many digits"  # the one other ValueError of json.loads


def load_recording(path: str) -> Recording:
    """Read and check a recording.

    Raises :class:`ReplayError` with ``file:line: ...`` in plain words when it
    is not one (or cannot be read). A recording cut short (no end line, a
    compressed stream ending early, a last line cut mid-way) loads with
    ``truncated`` set and a warning: its complete cycles replay. Every line
    is checked here, but what the cycles hold is read again as they replay
    (see the module's docstring): only a cycle or two is held at once.
    """
    loader = _Loader(path)
    loader.stream = os.path.isfile(path)  # a pipe (--replay /dev/stdin) is read once: all of it kept
    lines = _read(path, loader)
    while True:
        try:
            next(lines)
        except StopIteration as end:
            cut = end.value
            break
        except _Bad as exc:
            raise ReplayError(str(exc), None) from None
        if loader.cycle > 1 and loader.stream:
            loader.forget_before(loader.cycle)
    return loader.finish(cut)


def _read(path: str, loader: _Loader) -> Iterator[None]:
    """Feed ``path``'s lines to ``loader``, yielding after each; returns how the file ended early (or None).

    Raises :class:`ReplayError` for a file that is not a recording, and
    :class:`_Bad` (``file:line: ...``) for a line that does not belong.
    """
    import gzip
    import zlib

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
                        raise _Bad(f"{path}:{n}: {exc}") from None
                    yield
    except OSError as exc:  # a read error of the device, not of the format
        raise ReplayError(f"{path}:{n + 1}: cannot read the recording: {exc.strerror or exc}", None) from None
    return cut
