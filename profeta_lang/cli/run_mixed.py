"""``profeta run seller.asl buyer.pfa --replay run-{name}.jsonl``: a mixed system re-run from its recordings (and the loading and tracing a mixed run shares).

Each ``.pfa`` agent replays its own recording (what reached it, the ``.asl``
agents' messages among it: :mod:`profeta_lang.replay.player`), the ``.asl``
agents theirs (``run-asl.jsonl``: the ``.pfa`` agents' messages among it,
:mod:`profeta_lang.replay.asl_gateway`); nobody transmits. They take their
turns in the order of the live run's rounds, so the decisions and the output
come out the same. A recording of other programs is refused in one line.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from typing import Any

from ..core.errors import Diagnostic
from ..core.faults import describe
from .commands import EXIT_ABORT, EXIT_INTERRUPTED, EXIT_LOAD, EXIT_OK, EXIT_USAGE
from .output import stderr
from .run_common import close_all, make_reporter, open_output, program_digest

__all__ = ["replay_mixed", "trace_engine"]


def replay_mixed(args: argparse.Namespace, loaded: list[tuple[str, str, Any]], asl_specs: list[tuple[str | None, str]],
                 tools: Any) -> int:
    """Replay the mixed run of ``loaded`` (.pfa: name, path, program) and ``asl_specs`` from ``args.replay``; the exit status."""
    from ..core.clock import VirtualClock
    from ..launch.build import build_engine
    from ..replay import ReplayError, load_recording, prepare_replay
    from ..replay.asl_gateway import replay_rounds
    from .run_asl import load_asl

    clock = VirtualClock()  # the .pfa agents replay on the recorded times; the .asl side's real clock from its readings
    closers: list = []
    engines = []
    base = make_reporter(args.quiet, args.verbose)
    try:
        for agent, path, program in loaded:
            where = args.replay.replace("{name}", agent)
            try:
                recording = load_recording(where)
            except ReplayError as exc:
                stderr(f"profeta: {exc.message}")
                return EXIT_LOAD
            recorded = recording.header.get("source_sha1")
            if recording.header.get("agent") not in (None, agent) or (recorded and recorded != program_digest(path)):
                stderr(f"profeta: {where} was recorded from {recording.header.get('program') or 'another program'} "
                       f"as agent {recording.header.get('agent')}, not from {path} as it is now: "
                       "a replay needs the same programs")
                return EXIT_LOAD

            def report(d: Diagnostic, agent: str = agent) -> None:
                base(dataclasses.replace(d, message=f"[{agent}] {d.message}"))

            engine = build_engine(program, clock=clock, reporter=report, load=False, default=False, name=agent,
                                  cycle_time_limit=args.cycle_time_limit, cycle_step_limit=args.cycle_step_limit)
            engine.output_prefix = f"[{agent}] "
            if not trace_engine(args, engine, agent, closers):
                return EXIT_USAGE
            try:
                prepare_replay(engine, program, recording, sensors=not args.no_sensors)
            except Exception as exc:  # (a ReplayError too: its message)
                stderr(f"profeta: {path}: loading the program failed: {getattr(exc, 'message', None) or describe(exc)}")
                return EXIT_LOAD
            engines.append((engine, recording))
        jason = load_asl(args, asl_specs, clock=clock)
        if jason is None:
            return EXIT_LOAD
        failed = tools.start(jason, asl_specs)  # the recorded sources and company, the gateway from the recording
        if failed is not None:
            return failed
        try:
            replay_rounds(jason, tools.recording, engines, clock)
        except KeyboardInterrupt:
            return tools.finish("interrupted", EXIT_INTERRUPTED)
        except tools.stops() as exc:
            return tools.stopped(exc)
        except BaseException as exc:  # noqa: BLE001 - an engine bug: said in one line
            stderr(f"profeta: runtime abort: {describe(exc)}")
            return EXIT_ABORT
        finally:
            for engine, _ in engines:
                engine.shutdown()
            jason.shutdown()
        sys.stdout.flush()
        end = tools.recording.end
        return tools.finish("replayed", int(end.get("exit", EXIT_OK)) if end is not None else EXIT_OK)
    finally:
        close_all(closers)


def trace_engine(args: argparse.Namespace, engine: Any, agent: str, closers: list, joined: dict | None = None) -> bool:
    """A .pfa agent's --trace (lines marked with its name) and --trace-json; False when one cannot be written.

    ``--trace-json`` with ``{name}`` is a file for each agent; without it
    (``joined``, a dict the caller keeps for the run), one file all the
    agents share, every record naming its ``"agent"``, in the order the
    system ran them.
    """
    if args.verbose:
        from ..views.trace import TextTrace

        engine.add_observer(TextTrace(lambda line, a=agent: stderr(f"[{a}] {line}"), diagnostics=False))
    if args.trace_json:
        from ..views.trace import JsonTrace

        if joined is not None and "{name}" not in args.trace_json:
            out = joined.get("out")
            if out is None:
                out = joined["out"] = open_output(args.trace_json, "trace")
                if out is None:
                    return False
                closers.append(out.close)
            engine.add_observer(JsonTrace(out, agent=agent))
            return True
        out = open_output(args.trace_json.replace("{name}", agent), "trace")
        if out is None:
            return False
        closers.append(out.close)
        engine.add_observer(JsonTrace(out))
    return True
