"""What ``profeta run`` adds around a run of ``.asl`` agents: ``--trace``, ``--trace-json``, ``--record``, ``--replay``.

:meth:`AslRunTools.prepare` reads a recording before the system is loaded
(a replay runs on the clock the recording had); :meth:`~AslRunTools.start`
attaches the trace and the recorder or the player to the loaded system;
:meth:`~AslRunTools.finish` closes the files and gives the exit code.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable

from .commands import EXIT_INTERRUPTED, EXIT_LOAD, EXIT_OK, EXIT_USAGE
from .output import stderr
from .run_common import close_all, open_output

__all__ = ["AslRunTools"]


class AslRunTools:
    """The trace files, the recorder or the recording replayed, for one run of an :class:`~profeta_lang.engine.asl.mas.AslSystem`."""

    def __init__(self, args: argparse.Namespace, recording: Any = None):
        self.args = args
        self.recording = recording
        self.recorder: Any = None
        self.closers: list[Callable[[], None]] = []
        self.max_cycles: int | None = args.max_cycles
        self.until: float | None = args.until
        #: Beside .pfa agents or over Zenoh: "bus" or "zenoh" (a recording says so, a replay checks it) ...
        self.gateway: str | None = None
        #: ... and the .pfa agents beside, each name with its file's SHA-1.
        self.pfa: dict[str, str | None] = {}

    @classmethod
    def prepare(cls, args: argparse.Namespace) -> "AslRunTools | None":
        """The tools for ``args``; None when an option is wrong or the recording unreadable (said on stderr)."""
        if getattr(args, "no_sensors", False) and not args.replay:
            stderr("profeta: --no-sensors goes with --replay")
            return None
        recording = None
        if args.replay:
            from ..replay import ReplayError
            from ..replay.asl import load_asl_recording

            try:
                recording = load_asl_recording(args.replay)
            except ReplayError as exc:
                stderr(f"profeta: {exc.message}")
                return None
        tools = cls(args, recording)
        if recording is not None:  # the recorded run's limits, so that it ends where that one ended
            end = recording.end
            tools.max_cycles = end["end"] if end is not None else recording.header.get("max_cycles")
            tools.until = recording.header.get("until")
            if end is None and not args.quiet:
                stderr(f"profeta: warning: {args.replay}: the recording is cut short (no end line): "
                       "replaying as far as it goes")
        return tools

    @property
    def virtual(self) -> bool:
        """The clock to load the system on: a recording's own when replaying (a real one is replayed from its readings)."""
        if self.recording is not None:
            return self.recording.virtual
        return bool(self.args.virtual)

    def start(self, system: Any, specs: list[tuple[str | None, str]]) -> int | None:
        """Attach the trace, the recorder or the replay to ``system``; an exit code when that failed, else None."""
        args = self.args
        sinks = []
        if args.verbose:
            from ..views.asl_trace import AslTextTrace

            sinks.append(AslTextTrace(stderr))
        if args.trace_json:
            from ..views.asl_trace import AslJsonTrace

            out = open_output(args.trace_json, "trace")
            if out is None:
                return self._fail(EXIT_USAGE)
            self.closers.append(out.close)
            sinks.append(AslJsonTrace(out))
        if sinks:
            from ..engine.asl.trace import AslTracer, attach

            attach(system, AslTracer(sinks))
        if args.record:
            from ..replay.asl import AslRecorder, sources_digest

            out = open_output(args.record, "recording")
            if out is None:
                return self._fail(EXIT_USAGE)
            self.closers.append(out.close)
            self.recorder = AslRecorder(out, system, sources=[path for _, path in specs],
                                        sha1=sources_digest(system, specs), max_cycles=args.max_cycles, until=args.until,
                                        gateway=self.gateway, pfa=self.pfa)
        if self.recording is not None:
            from ..replay.asl import AslReplayDiverged, replay_into, sources_digest

            recorded = self.recording.header
            if recorded.get("sha1") != sources_digest(system, specs):
                names = ", ".join(str(s) for s in recorded.get("sources") or []) or "other sources"
                stderr(f"profeta: {args.replay} was recorded from {names}, not from "
                       f"{', '.join(path for _, path in specs)} as they are now: a replay needs the same sources")
                return self._fail(EXIT_LOAD)
            refused = self._other_company(recorded)
            if refused is not None:
                stderr(f"profeta: {args.replay} was recorded {refused}: a replay needs the same programs")
                return self._fail(EXIT_LOAD)
            try:
                replay_into(system, self.recording, act=not getattr(args, "no_sensors", False), warn=stderr)
            except AslReplayDiverged as exc:
                stderr(f"profeta: replay: {exc}")
                return self._fail(EXIT_LOAD)
        return None

    def _other_company(self, recorded: dict) -> str | None:
        """How the recorded run's company differs from this one's (other .pfa agents, Zenoh or not), or None."""
        def company(gateway: Any, pfa: Any) -> str:
            if not gateway:
                return "with no agents outside the .asl ones"
            if gateway == "zenoh":
                return "talking over Zenoh"
            return "beside the .pfa agents " + (", ".join(sorted(pfa or {})) or "(none)")

        def key(gateway: Any, pfa: Any) -> tuple:
            return (gateway or None, dict(pfa or {}) if gateway == "bus" else {})

        if key(recorded.get("gateway"), recorded.get("pfa")) == key(self.gateway, self.pfa):
            return None
        if recorded.get("gateway") == self.gateway == "bus" and sorted(recorded.get("pfa") or {}) == sorted(self.pfa):
            return f"beside other versions of the .pfa agents {', '.join(sorted(self.pfa))}"
        return f"{company(recorded.get('gateway'), recorded.get('pfa'))}, not {company(self.gateway, self.pfa)}"

    def stops(self) -> tuple[type[BaseException], ...]:
        """What ends a replay from inside the run: the recording's end, or a run that went another way."""
        if self.recording is None:
            return ()
        from ..replay.asl import AslReplayDiverged, AslReplayEnded

        return (AslReplayEnded, AslReplayDiverged)

    def stopped(self, exc: BaseException) -> int:
        """The replay stopped inside the run (:meth:`stops`): said, and the exit code."""
        from ..replay.asl import AslReplayDiverged

        sys.stdout.flush()
        if isinstance(exc, AslReplayDiverged):
            stderr(f"profeta: replay: the run went another way than the recorded one: {exc}")
            return self._fail(EXIT_LOAD)
        end = self.recording.end
        stderr("profeta: replay: the recording ends here"
               + (f" (the recorded run: {end.get('outcome')})" if end is not None else " (it is cut short)"))
        return self.finish("replayed", int(end.get("exit", EXIT_OK)) if end is not None else EXIT_INTERRUPTED)

    def finish(self, outcome: str, code: int) -> int:
        """Write the recording's end line, close the files; ``code`` (a replay: the recorded run's)."""
        if self.recorder is not None:
            self.recorder.close(outcome, code)
        if self.recording is not None and self.recording.end is not None and outcome != "replayed":
            code = int(self.recording.end.get("exit", code))
        close_all(self.closers)
        return code

    def _fail(self, code: int) -> int:
        close_all(self.closers)
        return code
