"""Record a run of Jason agents (``profeta run x.asl --record``) and replay it with the same decisions.

What reaches a system of ``.asl`` agents from outside, and is recorded:

* each agent's random generator as it starts (``.random``, ``math.random``,
  ``.shuffle`` draw from it; ``.set_random_seed`` is the program's own),
* on a real clock, every reading of the clock (``.wait``'s times, timers,
  deadlines, ``.nano_time``) and of the computer's date and time (``.time``,
  ``.date``, ``system.time``),
* the environment's percepts, per agent and cycle, when they change, and the
  result of each environment action.

The replay runs the same sources on a clock that gives back the recorded
readings (a virtual clock for a virtual-time run), percepts and action
results from the recording; the environment is still asked to act (so a
simulation prints what it printed), but its answers are the recording's.

The format, JSON lines (docs/trace.md): a header
``{"format": "profeta-asl-record/1", "sources": [...], "sha1": ..., "clock": "virtual"|"real", ...}``,
then ``{"now": [t, ...]}``, ``{"wall": [v, ...]}``, ``{"agent": A, "random": STATE}``,
``{"agent": A, "c": CYCLE, "percepts": [TEXT, ...]}``,
``{"agent": A, "c": CYCLE, "action": TEXT, "ok": BOOL, "error": TEXT|null}``,
the gateway's lines of a system beside ``.pfa`` agents or over Zenoh
(:mod:`.asl_gateway`; the header then says ``"gateway"``) and
``{"end": ROUNDS, "outcome": ..., "exit": N}``.
"""

from __future__ import annotations

import gzip
import hashlib
import json
from collections import deque
from pathlib import Path
from typing import IO, Any, Callable

from ..engine.asl.terms import to_text
from .asl_gateway import (AslReplayDiverged, AslReplayEnded, GatewayLog, RecordingGateway, ReplayGateway,
                          feed_gateway_line)
from .recording import ReplayError

__all__ = ["ASL_RECORD_FORMAT", "AslRecorder", "AslRecording", "AslReplayEnded", "AslReplayDiverged",
           "load_asl_recording", "sources_digest", "replay_into"]

#: The ``format`` of an ``.asl`` recording's header line.
ASL_RECORD_FORMAT = "profeta-asl-record/1"

_BATCH = 512  # clock readings per line


def sources_digest(system: Any, specs: list[tuple[str | None, str]]) -> str:
    """One SHA-1 of what decides a run: the files named (a ``.mas2j`` too) and each agent's source, by name."""
    h = hashlib.sha1()
    files = [path for _, path in specs] + [a.program.path for a in system.agents.values() if a.program.path]
    names = [name for name in system.agents]
    for path in files:
        try:
            h.update(Path(path).read_bytes())
        except OSError:
            h.update(path.encode())
        h.update(b"\0")
    h.update("\0".join(names).encode())
    return h.hexdigest()


# ---------------------------------------------------------------- recording


def _python_random() -> list:
    """The state of Python's own generator, which an environment class may draw from (``random.randint``)."""
    import random

    version, state, gauss = random.getstate()
    return [version, list(state), gauss]


class _RecordingClock:
    """The run's clock, every reading of it written down (``now``, and the computer's date and time)."""

    def __init__(self, inner: Any, rec: "AslRecorder"):
        self._inner = inner
        self._rec = rec
        self.virtual = inner.virtual
        self._last = 0.0

    def now(self) -> float:
        t = self._last = self._inner.now()
        self._rec._batch("now", t)
        return t

    def peek(self) -> float:
        """The last reading, read again without a new one (for the trace, which must not change the recording)."""
        return self._last

    def wall_reading(self, read: Callable[[], Any]) -> Any:
        v = read()
        self._rec._batch("wall", v)
        return v

    def __getattr__(self, name: str) -> Any:  # sleep, plus, advance_to: the real clock's own
        return getattr(self._inner, name)


class _RecordingEnvironment:
    """The environment, its percepts and action results written down as the agents see them."""

    def __init__(self, inner: Any, system: Any, rec: "AslRecorder"):
        self._inner = inner
        self._system = system
        self._rec = rec
        self._last: dict[str, list] = {}
        self._now: dict[str, list] = {}

    def percepts_for(self, agent: str) -> set:
        now = self._inner.percepts_list(agent)  # read once a cycle: percepts_list below gives the same
        self._now[agent] = now
        if now != self._last.get(agent):
            self._last[agent] = now
            self._rec._line({"agent": agent, "c": self._system.agents[agent].cycles,
                             "percepts": [to_text(p) for p in now]})
        return set(now)

    def percepts_list(self, agent: str) -> list:
        return list(self._now.get(agent, ()))

    def execute_action(self, agent: str, action: Any) -> bool:
        line = {"agent": agent, "c": self._system.agents[agent].cycles, "action": to_text(action)}
        try:
            ok = bool(self._inner.execute_action(agent, action))
        except Exception as exc:
            self._rec._line(dict(line, ok=False, error=[type(exc).__name__, str(exc)]))
            raise
        self._rec._line(dict(line, ok=ok, error=None))
        return ok

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


class AslRecorder:
    """Writes the recording of ``system``'s run to ``out``: install it before the run, :meth:`close` after."""

    def __init__(self, out: IO[str], system: Any, *, sources: list[str], sha1: str, max_cycles: int | None,
                 until: float | None, gateway: str | None = None, pfa: dict | None = None):
        self.out = out
        self.system = system
        self._batches: dict[str, list] = {"now": [], "wall": []}
        header = {"format": ASL_RECORD_FORMAT, "sources": sources, "sha1": sha1,
                  "clock": "virtual" if system.clock.virtual else "real", "seed": system.seed,
                  "max_cycles": max_cycles, "until": until, "python_random": _python_random()}
        if system.gateway is not None:  # beside .pfa agents ("bus", their names and digests in "pfa") or over Zenoh
            header.update(gateway=gateway or "bus", pfa=pfa or {})
            system.gateway = RecordingGateway(system.gateway, system, self, system.clock)
        self._line(header)
        if not system.clock.virtual:  # a virtual clock's readings follow from the run itself
            clock = _RecordingClock(system.clock, self)
            system.clock = clock
            for agent in system.agents.values():
                agent.clock = clock
        if system.environment is not None:
            system.environment = _RecordingEnvironment(system.environment, system, self)
        for agent in system.agents.values():
            self._random(agent)
        add_agent = system.add_agent

        def add_and_record(*args: Any, **kw: Any) -> Any:  # .create_agent: its generator too
            agent = add_agent(*args, **kw)
            self._random(agent)
            return agent

        system.add_agent = add_and_record

    def _random(self, agent: Any) -> None:
        self._line({"agent": agent.name, "random": agent.random.getstate()[1]})

    def _line(self, obj: dict) -> None:
        for kind, batch in self._batches.items():  # readings before this line come first
            if batch:
                self._flush(kind)
        self.out.write(json.dumps(obj) + "\n")

    def _batch(self, kind: str, value: Any) -> None:
        batch = self._batches[kind]
        batch.append(value)
        if len(batch) >= _BATCH:
            self._flush(kind)

    def _flush(self, kind: str) -> None:
        self.out.write(json.dumps({kind: self._batches[kind]}) + "\n")
        self._batches[kind] = []

    def close(self, outcome: str, exit_status: int) -> None:
        """Write the end line: how many rounds ran and how the run ended."""
        self._line({"end": self.system.rounds, "outcome": outcome, "exit": exit_status})


# ---------------------------------------------------------------- reading back


class AslRecording:
    """A recording read back: its header, the readings by kind, and per agent its generators, percepts and actions."""

    def __init__(self, path: str, header: dict):
        self.path = path
        self.header = header
        self.now: deque = deque()
        self.wall: deque = deque()
        self.random: dict[str, deque] = {}
        self.percepts: dict[str, deque] = {}
        self.actions: dict[str, deque] = {}
        self.gateway = GatewayLog()  # what came and went through the gateway (asl_gateway.py)
        self.end: dict | None = None

    @property
    def virtual(self) -> bool:
        return self.header.get("clock") == "virtual"


def _open(path: str) -> IO[bytes]:
    raw = open(path, "rb")
    if raw.peek(2)[:2] == b"\x1f\x8b":
        return gzip.GzipFile(fileobj=raw, mode="rb")  # type: ignore[return-value]
    return raw


def load_asl_recording(path: str) -> AslRecording:
    """Read an ``.asl`` recording; :class:`~.recording.ReplayError` (``file:line: ...``) when it is not one."""
    try:
        stream = _open(path)
    except OSError as exc:
        raise ReplayError(f"cannot read the recording {path}: {exc.strerror or exc}", None) from None
    rec: AslRecording | None = None
    n = 0
    try:
        with stream:
            for n, raw in enumerate(stream, 1):
                try:
                    obj = json.loads(raw.decode("utf-8"))
                except (ValueError, UnicodeDecodeError):
                    if rec is not None and not raw.endswith(b"\n"):
                        break  # a last line cut mid-way: the run stopped there
                    raise ReplayError(f"{path}:{n}: not a JSON line", None) from None
                if not isinstance(obj, dict):
                    raise ReplayError(f"{path}:{n}: not a recording line (a JSON object)", None)
                if rec is None:
                    rec = _header(path, obj)
                    continue
                _feed(path, n, rec, obj)
    except (OSError, EOFError, gzip.BadGzipFile) as exc:
        if rec is None:
            raise ReplayError(f"{path}: cannot read the recording: {exc}", None) from None
    if rec is None:
        raise ReplayError(f"{path}: the recording is empty", None)
    return rec


def _header(path: str, obj: dict) -> AslRecording:
    fmt = obj.get("format")
    if fmt == "profeta-record/1":
        raise ReplayError(f"{path} is the recording of a .pfa program, not of .asl agents", None)
    if fmt != ASL_RECORD_FORMAT:
        raise ReplayError(f"{path}:1: not a recording of .asl agents (its format is {json.dumps(fmt)}, "
                          f"not {ASL_RECORD_FORMAT})", None)
    if obj.get("clock") not in ("virtual", "real") or not isinstance(obj.get("sha1"), str):
        raise ReplayError(f"{path}:1: the header needs a clock (virtual or real) and the sources' sha1", None)
    return AslRecording(path, obj)


def _feed(path: str, n: int, rec: AslRecording, obj: dict) -> None:
    def bad(what: str) -> ReplayError:
        return ReplayError(f"{path}:{n}: {what}", None)

    if "now" in obj or "wall" in obj:
        kind = "now" if "now" in obj else "wall"
        values = obj[kind]
        if not isinstance(values, list) or not all(isinstance(v, (int, float)) and v is not True and v is not False
                                                   for v in values):
            raise bad(f'"{kind}" must be a list of numbers')
        getattr(rec, kind).extend(values)
        return
    if feed_gateway_line(rec.gateway, obj, bad):
        return
    if "end" in obj:
        if not isinstance(obj["end"], int):
            raise bad('"end" must be the number of rounds run')
        rec.end = obj
        return
    agent = obj.get("agent")
    if not isinstance(agent, str) or not agent:
        raise bad("a line of an agent must name it (\"agent\")")
    if "random" in obj:
        if not isinstance(obj["random"], int):
            raise bad('"random" must be a generator state (an integer)')
        rec.random.setdefault(agent, deque()).append(obj["random"])
    elif "percepts" in obj:
        if not isinstance(obj.get("c"), int) or not isinstance(obj["percepts"], list) or \
                not all(isinstance(p, str) for p in obj["percepts"]):
            raise bad('percepts need a cycle "c" and a list of literals as text')
        rec.percepts.setdefault(agent, deque()).append((obj["c"], obj["percepts"]))
    elif "action" in obj:
        if not isinstance(obj.get("c"), int) or not isinstance(obj["action"], str) or not isinstance(obj.get("ok"), bool):
            raise bad('an action needs a cycle "c", its text and "ok" (true or false)')
        rec.actions.setdefault(agent, deque()).append((obj["c"], obj["action"], obj["ok"], obj.get("error")))
    else:
        raise bad("not a line of an .asl recording")


# ---------------------------------------------------------------- replaying


class _ReplayClock:
    """Gives back the recorded run's clock readings, in order; sleeping takes no time."""

    def __init__(self, rec: AslRecording):
        self._rec = rec
        self.virtual = False  # it stands for the real clock the run had (its date and time readings too)
        self._last = 0.0

    def now(self) -> float:
        if not self._rec.now:
            raise AslReplayEnded()
        self._last = self._rec.now.popleft()
        return self._last

    def peek(self) -> float:
        return self._last

    def wall_reading(self, read: Callable[[], Any]) -> Any:
        if not self._rec.wall:
            raise AslReplayEnded()
        return self._rec.wall.popleft()

    def sleep(self, seconds: float) -> None:
        pass

    def plus(self, t: float, seconds: float) -> float:
        return t + seconds


class _RecordedError(Exception):
    pass


class _ReplayEnvironment:
    """The environment's percepts and action results, from the recording; the environment still acts (``act``)."""

    def __init__(self, inner: Any, system: Any, rec: AslRecording, act: bool, warn: Callable[[str], None]):
        self._inner = inner
        self._system = system
        self._rec = rec
        self._act = act
        self._warn = warn
        self._now: dict[str, list] = {}

    def percepts_for(self, agent: str) -> set:
        queue = self._rec.percepts.get(agent)
        cycle = self._system.agents[agent].cycles
        if queue and queue[0][0] == cycle:
            parse = self._system.parse_term
            self._now[agent] = [parse(text) for text in queue.popleft()[1]]
        return set(self._now.get(agent, ()))

    def percepts_list(self, agent: str) -> list:
        return list(self._now.get(agent, ()))

    def execute_action(self, agent: str, action: Any) -> bool:
        queue = self._rec.actions.get(agent)
        text = to_text(action)
        cycle = self._system.agents[agent].cycles
        if not queue:
            if self._rec.end is None:  # a recording cut short: the recorded run stopped before this
                raise AslReplayEnded()
            raise AslReplayDiverged(f"{agent} does the action {text} at its cycle {cycle}, "
                                    "which the recorded run did not do")
        c, recorded, ok, error = queue.popleft()
        if (c, recorded) != (cycle, text):
            raise AslReplayDiverged(f"{agent} does the action {text} at its cycle {cycle}; "
                                    f"the recorded run did {recorded} at its cycle {c}")
        if self._act and self._inner is not None:
            try:
                self._inner.execute_action(agent, action)
            except Exception:  # its answer is the recording's
                pass
        if isinstance(error, list) and len(error) == 2:
            raise type(str(error[0]), (_RecordedError,), {})(str(error[1]))
        return ok

    def stop(self) -> None:
        if self._inner is not None:
            self._inner.stop()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)


def replay_into(system: Any, rec: AslRecording, *, act: bool = True, warn: Callable[[str], None] = print) -> None:
    """Make ``system`` (loaded from the recorded sources) replay ``rec``: its clock, generators and environment."""
    py = rec.header.get("python_random")
    if isinstance(py, list) and len(py) == 3 and isinstance(py[1], list):
        import random

        try:  # the environment's own draws come out as they did
            random.setstate((py[0], tuple(py[1]), py[2]))
        except (TypeError, ValueError):
            warn(f"profeta: warning: {rec.path}: the state of Python's generator does not load; "
                 "an environment that draws from it may answer otherwise")
    if not rec.virtual:
        clock = _ReplayClock(rec)
        system.clock = clock
        for agent in system.agents.values():
            agent.clock = clock
    if system.environment is not None or rec.percepts or rec.actions:
        system.environment = _ReplayEnvironment(system.environment, system, rec, act, warn)
    if rec.header.get("gateway"):  # the agents outside, from the recording: no transport is opened
        system.gateway = ReplayGateway(system, rec)

    def restore(agent: Any) -> None:
        queue = rec.random.get(agent.name)
        if not queue:
            if rec.end is None:  # a recording cut short: the recorded run stopped before this
                raise AslReplayEnded()
            raise AslReplayDiverged(f"the agent {agent.name} is not in the recorded run")
        state = queue.popleft()
        agent.random.setstate(("java.util.Random", state, None))

    for agent in system.agents.values():
        restore(agent)
    add_agent = system.add_agent

    def add_and_restore(*args: Any, **kw: Any) -> Any:
        agent = add_agent(*args, **kw)
        restore(agent)
        return agent

    system.add_agent = add_and_restore
