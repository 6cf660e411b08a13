"""``profeta run a.pfa b.pfa ...``: several programs as the agents of one system, on one clock and one bus."""

from __future__ import annotations

import argparse
from typing import Callable

from ..core.errors import Diagnostic
from ..core.faults import describe
from .commands import EXIT_LIMIT, EXIT_LOAD, EXIT_USAGE
from .load import load_program
from .output import stderr
from .run_common import (
    agent_name,
    close_all,
    make_reporter,
    open_output,
    program_digest,
    signal_exit,
)

__all__ = ["run_system"]


def run_system(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
    """``profeta run a.pfa b.pfa ...``: the programs as agents of one system, one clock, one bus (R23)."""
    import dataclasses

    from ..agents.system import System
    from ..core.clock import RealClock, VirtualClock
    from ..engine.machine import RunResult
    from ..launch.build import build_engine, run_limits, uses_virtual_time
    from ..launch.signals import SignalStop

    for flag, given in (("--replay", args.replay), ("--listen", args.listen), ("--connect", args.connect),
                        ("--name", args.name), ("--trace-json", args.trace_json)):
        if given:
            stderr(f"profeta: {flag} takes one program; with several, they run as one system in this process")
            return EXIT_USAGE
    if args.record and "{name}" not in args.record:
        stderr("profeta: with several programs, --record needs {name} in the path (run-{name}.jsonl): one file an agent")
        return EXIT_USAGE
    loaded = []
    for name, path in specs:
        program = load_program(path, "{path} not run: {errors}", warnings=not args.quiet)
        if program is None:
            return EXIT_LOAD
        loaded.append((agent_name(name, program, path), path, program))
    virtual = args.virtual if args.virtual is not None else any(uses_virtual_time(p) for _, _, p in loaded)
    system = System(VirtualClock() if virtual else RealClock())
    base = make_reporter(args.quiet, args.verbose)
    closers: list[Callable[[], None]] = []
    try:
        for agent, path, program in loaded:
            def report(d: Diagnostic, agent: str = agent) -> None:
                base(dataclasses.replace(d, message=f"[{agent}] {d.message}"))

            engine = build_engine(program, clock=system.clock, reporter=report, load=False, default=False, name=agent,
                                  cycle_time_limit=args.cycle_time_limit, cycle_step_limit=args.cycle_step_limit)
            engine.output_prefix = f"[{agent}] "
            if args.verbose:
                from ..views.trace import TextTrace

                engine.add_observer(TextTrace(lambda line, a=agent: stderr(f"[{a}] {line}"), diagnostics=False))
            if args.record:
                from ..replay import Recorder

                out = open_output(args.record.replace("{name}", agent), "recording")
                if out is None:
                    return EXIT_USAGE
                closers.append(out.close)
                recorder = Recorder(out, engine, program=path, agent=agent,
                                    clock="virtual" if virtual else "real", source_sha1=program_digest(path))
                closers.insert(0, recorder.close)
                engine.add_observer(recorder)
            try:
                system.add(engine)
            except ValueError as exc:
                stderr(f"profeta: {exc}")
                return EXIT_USAGE
        for (_, path, program), engine in zip(loaded, system.agents):
            try:
                engine.load(program)
            except Exception as exc:
                stderr(f"profeta: {path}: loading the program failed: {describe(exc)}")
                return EXIT_LOAD
        limits = run_limits(loaded[0][2], max_cycles=args.max_cycles, wall_timeout=args.timeout)
        with SignalStop(system) as signals:
            signals.arm_timeout(limits["wall_timeout"])
            try:
                outcome = system.run(max_rounds=limits["max_cycles"], until=args.until,
                                     wall_timeout=limits["wall_timeout"])
            finally:
                signals.disarm()
                system.shutdown()
    finally:
        close_all(closers)
    stopped = signal_exit(signals)
    if stopped is not None:
        return stopped
    if outcome is RunResult.HALTED:
        return system.exit_status()
    if outcome is RunResult.IDLE:
        halted = [a.name for a in system.agents if a.halted]
        waiting = [a.name for a in system.agents if not a.halted]
        stderr(f"profeta: nothing more can happen: {', '.join(waiting)} wait{'s' if len(waiting) == 1 else ''} for "
               f"input that cannot come" + (f" ({', '.join(halted)} halted)" if halted else ""))
        return system.exit_status()
    if outcome is RunResult.CYCLE_LIMIT:
        stderr(f"profeta: stopped after {limits['max_cycles']} rounds without every agent halting")
    else:
        stderr("profeta: time limit reached before every agent halted")
    return EXIT_LIMIT
