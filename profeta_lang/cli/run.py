"""``profeta run``: its options, and one program's run (live, recorded or replayed); several: :mod:`.run_system`."""

from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path
from typing import Any, Callable

from ..core.errors import LoadTimeLimit
from ..core.faults import describe
from .commands import (
    EXIT_ABORT,
    EXIT_FINDINGS,
    EXIT_INTERRUPTED,
    EXIT_LIMIT,
    EXIT_LOAD,
    EXIT_OK,
    EXIT_TERMINATED,
    EXIT_USAGE,
    command,
)
from .load import load_program, load_time_limit
from .output import stderr
from .run_asl import is_asl, run_asl
from .run_common import (
    FAIL_FAST_LINE,
    FailFast,
    agent_name,
    close_all,
    make_reporter,
    open_output,
    program_digest,
    signal_exit,
    signalled_outcome,
)
from .run_fleet import add_fleet_options, misplaced_fleet_option, open_failed, over_zenoh, zenoh_transport
from .run_inspect import add_inspect_options, check_inspect_args, run_inspected
from .run_replay import run_replay
from .run_system import run_system

__all__ = ["cmd_run"]


def _configure_run(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="[NAME=]FILE.pfa",
                   help="the program to run; several make a multi-agent system in one process, on one clock "
                        "(r1=forklift.pfa r2=forklift.pfa dispatcher.pfa: NAME= names the agent, else the file's stem)")
    p.add_argument("--name", default=None, metavar="NAME",
                   help="the agent's name, how its peers send to it (default: `option name`, else the file's stem)")
    p.add_argument("--listen", action="append", default=[], metavar="ENDPOINT",
                   help="talk to agents in other processes over Zenoh, listening on ENDPOINT (tcp/127.0.0.1:7447); "
                        "repeatable; needs the zenoh extra")
    p.add_argument("--connect", action="append", default=[], metavar="ENDPOINT",
                   help="talk to agents in other processes over Zenoh, connecting to ENDPOINT; repeatable")
    p.add_argument("--fleet", default="profeta", metavar="NAME",
                   help="with --listen/--connect: the fleet's name, the first part of every Zenoh key (default: profeta)")
    p.add_argument("--lockstep", default=None, metavar="A,B,...",
                   help="with --listen/--connect/--router: run the fleet on one virtual clock, in rounds as one process "
                        "runs them; give every agent the same list of the fleet's agents, in the order they run "
                        "(the first leads)")
    add_fleet_options(p)
    p.add_argument("--max-cycles", type=int, default=None, metavar="N", help="stop after N cycles")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS", help="stop after SECONDS of wall time")
    p.add_argument("--until", type=float, default=None, metavar="T", help="stop when the engine clock reaches T")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--virtual-time", dest="virtual", action="store_true", default=None,
                       help="run on a virtual clock (the default when the program says `option virtual_time = True`)")
    clock.add_argument("--real-time", dest="virtual", action="store_false", help="run on the real clock")
    p.add_argument("--until-idle", action="store_true", help="stop (exit 0) when nothing is left to do")
    p.add_argument("--fail-fast", action="store_true",
                   help="for development: stop at the first failure no plan handles, after its diagnostic (exit 1); "
                        "without it a failing sensor or plan is reported and the run goes on (R12, R22)")
    verbosity = p.add_mutually_exclusive_group()
    verbosity.add_argument("-q", "--quiet", action="store_true", help="no warnings, only errors, on stderr")
    verbosity.add_argument("-v", "--verbose", "--trace", dest="verbose", action="store_true",
                           help="trace every cycle's decisions on stderr: event, plan (file:line), bindings, "
                                "steps, belief and stage changes, failures")
    p.add_argument("--trace-json", metavar="FILE", default=None,
                   help="write the trace as JSON lines to FILE (one object per trace event; see docs/trace.md)")
    replay = p.add_mutually_exclusive_group()
    replay.add_argument("--record", metavar="FILE", default=None,
                        help="record the run's external input (sensor readings, asserted beliefs, goals) to FILE")
    replay.add_argument("--replay", metavar="FILE", default=None,
                        help="re-run from a recording made with --record: same inputs at the same cycles, same decisions")
    p.add_argument("--cycle-time-limit", type=float, default=None, metavar="SECONDS",
                   help="watchdog: cut short a cycle whose plans run longer than SECONDS of wall time without "
                        "ending (default: `option cycle_time_limit`, else 10; 0: no limit)")
    p.add_argument("--cycle-step-limit", type=int, default=None, metavar="N",
                   help="watchdog: cut short a cycle whose plans run more than N steps (default: "
                        "`option cycle_step_limit`, else none)")
    p.add_argument("--render", metavar="FILE", default=None,
                   help="pictures of a simulated world (profeta_lang.sim, docs/simulators.md): "
                        "FILE.gif for an animation, any other path for a folder of PNG frames")
    p.add_argument("--no-sensors", action="store_true",
                   help="with --replay: do not build the program's sensors at all (by default they are "
                        "polled, so a simulated world moves on, but what they return is replaced by the recording)")
    add_inspect_options(p)


def _agent_specs(files: list[str]) -> list[tuple[str | None, str]]:
    """``[NAME=]FILE`` arguments as (name or None, path)."""
    specs = []
    for item in files:
        name, sep, path = item.partition("=")
        if sep and name and not Path(item).exists() and "/" not in name:
            specs.append((name, path))
        else:
            specs.append((None, item))
    return specs


@command("run", "load, check and run a .pfa program, or Jason's .asl agents and .mas2j projects (several: a multi-agent system)", _configure_run)
def cmd_run(args: argparse.Namespace) -> int:
    specs = _agent_specs(args.files)
    if args.render:  # asked before the programs load: their worlds are made with it
        from ..sim import request_render

        request_render(args.render)
    if misplaced_fleet_option(args):
        return EXIT_USAGE
    if args.inspect is not None and _inspect_refused(args, specs):
        return EXIT_USAGE
    if args.lockstep and any(is_asl(path) for _, path in specs):
        stderr("profeta: --lockstep runs .pfa agents only (Jason's .asl agents over Zenoh have no lock-step yet)")
        return EXIT_USAGE
    if args.fail_fast and (args.replay or args.lockstep or any(is_asl(path) for _, path in specs)):
        stderr("profeta: --fail-fast does not go with " + (
            "--replay: a replay runs its recording to the end" if args.replay else
            "--lockstep: a lock-step fleet ends together" if args.lockstep else
            "Jason's .asl agents yet: it stops .pfa programs"))
        return EXIT_USAGE
    if args.lockstep and len(specs) > 1:
        stderr("profeta: --lockstep takes one program: run each agent of the fleet as its own profeta run")
        return EXIT_USAGE
    if any(is_asl(path) for _, path in specs):
        if all(is_asl(path) for _, path in specs) and not over_zenoh(args):
            return run_asl(args, specs)
        return run_system(args, specs)  # .asl beside .pfa, or over Zenoh (R32)
    if len(specs) > 1:
        return run_system(args, specs)
    name, args.file = specs[0]
    args.name = args.name or name
    return _run_one(args)


def _inspect_refused(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> bool:
    """True (and said) when ``--inspect`` cannot go with this run."""
    if any(is_asl(path) for _, path in specs):
        stderr("profeta: --inspect does not show Jason's .asl agents yet: use `profeta repl agent.asl`, or --trace")
        return True
    if args.replay:
        stderr(f"profeta: to inspect a recording: profeta inspect {args.replay} {specs[0][1]}")
        return True
    return check_inspect_args(args) is None


def _run_one(args: argparse.Namespace) -> int:
    from ..launch.build import build_engine, uses_virtual_time

    path = args.file
    try:
        with load_time_limit(args.timeout):  # --timeout covers a module that never finishes importing
            program = load_program(path, "{path} not run: {errors}", warnings=not args.quiet)
    except LoadTimeLimit:
        return EXIT_LIMIT  # said by load_program
    if program is None:
        return EXIT_LOAD
    options = dict(program.options)
    recording = None
    if args.no_sensors and not args.replay:
        stderr("profeta: --no-sensors goes with --replay")
        return EXIT_USAGE
    if args.replay:
        from ..replay import ReplayError, load_recording

        try:
            recording = load_recording(args.replay)
        except ReplayError as exc:
            stderr(f"profeta: {exc.message}")
            return EXIT_LOAD
        if not args.quiet:
            for warning in recording.warnings:
                stderr(f"profeta: warning: {warning}")
    # The program's options (clock, poll period, watchdog) as every runner applies them
    # (launch/build.py); build_engine also makes it PROFETA's engine, for the paper's
    # PROFETA.assert_belief(...) in the program's actions.
    from .run_lockstep import lockstep_names, lockstep_refusal

    name = agent_name(args.name, program, path)
    lockstep = lockstep_names(args) if recording is None else []
    refused = None if recording is not None else lockstep_refusal(
        args, name, uses_virtual_time(program, args.virtual) or bool(lockstep))
    if refused is not None:
        stderr(refused)
        return EXIT_USAGE
    if lockstep and args.inspect is not None:
        stderr("profeta: --inspect does not show a lock-step fleet yet: use --trace or --trace-json")
        return EXIT_USAGE
    reporter = make_reporter(args.quiet, args.verbose)
    if args.fail_fast:
        reporter = FailFast(reporter)
    engine = build_engine(program, virtual=True if recording is not None or lockstep else args.virtual,
                          reporter=reporter, load=False,
                          cycle_time_limit=args.cycle_time_limit, cycle_step_limit=args.cycle_step_limit,
                          name=name)
    if isinstance(reporter, FailFast):
        reporter.attach(engine.stop)
    from ..launch.signals import SignalStop

    if over_zenoh(args) and recording is None:
        transport = zenoh_transport(args, [engine.name], lockstep=lockstep or None)
        if transport is None:
            return EXIT_USAGE
        try:
            engine.connect(transport)
        except Exception as exc:  # a bad endpoint, a port in use, a router that refused: said in one line
            return open_failed(args, exc)

    if args.verbose:
        engine.add_observer(_trace_printer())
    closers: list[Callable[[], None]] = []
    # SIGINT and SIGTERM stop the engine, also inside a cycle or in user code
    # that blocks; the files are finished in any case (R21).
    with SignalStop(engine) as signals:
        try:
            code = _run_engine(args, engine, program, options, recording, closers, signals)
        finally:
            signals.disarm()
            engine.shutdown(signals.reason())  # the stop plans (R37), stop() hooks, threads (R20)
            close_all(closers)
    stopped = signal_exit(signals)
    if stopped is None and isinstance(reporter, FailFast) and reporter.failed and code not in (
            EXIT_USAGE, EXIT_LOAD, EXIT_ABORT):
        stderr(FAIL_FAST_LINE)
        return EXIT_FINDINGS
    return code if stopped is None else stopped


def _trace_printer() -> Callable[[Any], None]:
    from ..views.trace import TextTrace

    return TextTrace(stderr, diagnostics=False)  # the reporter prints them, with the caret


def _run_engine(args: argparse.Namespace, engine: Any, program: Any, options: dict, recording: Any, closers: list,
                signals: Any) -> int:
    """Load and run (or replay); the exit code. ``signals`` is the :class:`~profeta_lang.launch.signals.SignalStop` in force."""
    from ..engine.machine import RunResult
    from ..launch.build import run_limits

    path = args.file
    if args.trace_json:
        from ..views.trace import JsonTrace

        out = open_output(args.trace_json, "trace")
        if out is None:
            return EXIT_USAGE
        closers.append(out.close)
        engine.add_observer(JsonTrace(out))
    if args.record:
        from ..replay import Recorder

        out = open_output(args.record, "recording")
        if out is None:
            return EXIT_USAGE
        closers.append(out.close)
        recorder = Recorder(out, engine, program=path, clock="virtual" if engine.clock.virtual else "real",
                            source_sha1=program_digest(path))
        closers.insert(0, recorder.close)
        engine.add_observer(recorder)
    if recording is not None:
        return run_replay(args, engine, program, recording, signals)
    try:
        engine.load(program)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except Exception as exc:
        stderr(f"profeta: {path}: loading the program failed: {type(exc).__name__}: {exc}")
        if args.verbose:
            traceback.print_exc()
        return EXIT_LOAD
    limits = run_limits(program, max_cycles=args.max_cycles, wall_timeout=args.timeout)
    max_cycles, timeout = limits["max_cycles"], limits["wall_timeout"]
    signals.arm_timeout(timeout)
    if getattr(engine._transport, "leader", None) is not None:  # a lock-step fleet (R34): its rounds, its outcome
        from .run_lockstep import run_lockstep

        return run_lockstep(args, engine, engine._transport, signals, max_cycles, timeout)
    try:
        if args.inspect is not None:  # the run in the inspector's thread, this one serving the page's address
            outcome = run_inspected(args, engine, {engine.name: path}, signals, dict(
                max_cycles=max_cycles, until=args.until, wall_timeout=timeout, stop_when_idle=args.until_idle))
            if isinstance(outcome, int):
                return outcome
        else:
            outcome = engine.run(
                max_cycles=max_cycles, until=args.until, wall_timeout=timeout, stop_when_idle=args.until_idle
            )
    except KeyboardInterrupt:
        outcome = RunResult.INTERRUPTED
    except BaseException as exc:  # noqa: BLE001 - an engine bug: said in one line, the files still finished
        stderr(f"profeta: runtime abort: {describe(exc)}")
        if args.verbose:
            traceback.print_exc()
        return EXIT_ABORT
    signals.disarm()
    sys.stdout.flush()
    outcome = signalled_outcome(outcome, signals)
    if args.record:
        recorder.outcome = outcome.value
    if args.record and getattr(recorder, "unrecorded", 0):
        stderr(f"profeta: warning: {recorder.unrecorded} input(s) or reading(s) held values a recording cannot keep; "
               "they were not recorded")
    if outcome is RunResult.HALTED:
        return int(getattr(engine, "exit_status", 0) or 0)  # halt(N) chooses the code
    if outcome in (RunResult.IDLE, RunResult.STOPPED):
        return EXIT_OK
    if outcome in (RunResult.INTERRUPTED, RunResult.TERMINATED):
        return EXIT_TERMINATED if outcome is RunResult.TERMINATED else EXIT_INTERRUPTED  # said by cmd_run
    if outcome is RunResult.CYCLE_LIMIT:
        stderr(f"profeta: stopped after {max_cycles} cycles without halt()")
    else:
        stderr("profeta: time limit reached without halt()")
    return EXIT_LIMIT
