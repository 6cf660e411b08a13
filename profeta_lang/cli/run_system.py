"""``profeta run a.pfa b.pfa ...``: several programs as the agents of one system, on one clock and one bus.

``.asl`` files among them run as Jason's agents on the same clock and bus
(R32); ``profeta run --listen/--connect agent.asl`` runs one Jason agent
that talks over Zenoh. Several ``.pfa`` programs with ``--listen/--connect/--router``
run as one system whose bus reaches other processes over one Zenoh session
(agents/zenoh_bus.py).
"""

from __future__ import annotations

import argparse
from typing import Any, Callable

from ..core.errors import Diagnostic, LoadTimeLimit
from ..core.faults import describe
from .commands import EXIT_FINDINGS, EXIT_LIMIT, EXIT_LOAD, EXIT_USAGE
from .load import load_program, load_time_limit
from .output import stderr
from .run_asl import is_asl, load_asl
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
from .run_fleet import VIRTUAL_REFUSAL, open_failed, over_zenoh, zenoh_transport
from .run_mixed import trace_engine

__all__ = ["ASL_SIDE", "fleet_outcome", "run_system"]

#: Virtual time for Jason's agents over Zenoh: each process would have a clock of its own (R34).
ASL_REFUSAL = ("profeta: virtual time over the network needs one clock for the whole fleet, and Jason's .asl "
               "agents over Zenoh have no lock-step yet: run them with --real-time (the default)")

#: What ``{name}`` is in the paths of the .asl agents' files (--record, --replay, --trace-json) in a mixed run.
ASL_SIDE = "asl"


def run_system(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
    """``profeta run a.pfa b.pfa ...``: the programs as agents of one system, one clock, one bus (R23).

    Every line an agent's code writes on stdout starts with its name, ``[r1] ``, what its Python
    actions print as what ``show_line`` prints (:mod:`profeta_lang.agents.output`).
    """
    from ..agents.output import agent_output

    with agent_output():
        return _run_system(args, specs)


def _run_system(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
    import dataclasses

    from ..agents.system import System
    from ..core.clock import RealClock, VirtualClock
    from ..launch.build import build_engine, run_limits, uses_virtual_time
    from ..launch.signals import SignalStop

    if any(is_asl(path) for _, path in specs) and over_zenoh(args):
        return _run_asl_over_zenoh(args, specs)
    asl_specs = [spec for spec in specs if is_asl(spec[1])]
    specs = [spec for spec in specs if not is_asl(spec[1])]
    networked = over_zenoh(args)  # several .pfa agents of this process on one session (agents/zenoh_bus.py)
    if args.name:
        stderr("profeta: --name takes one program; with several, name each NAME=file.pfa")
        return EXIT_USAGE
    for flag, given in (("--record", args.record), ("--replay", args.replay), ("--trace-json", args.trace_json)):
        if given and "{name}" not in given and (flag != "--trace-json" or asl_specs):
            why = ("a recording is one agent's input, replayed alone" if flag != "--trace-json"
                   else "a joined trace is for .pfa agents only")
            stderr(f"profeta: with several programs, {flag} needs {{name}} in the path (run-{{name}}.jsonl): "
                   f"one file an agent, {ASL_SIDE} for the .asl agents together ({why})")
            return EXIT_USAGE
    if args.replay and not asl_specs:
        stderr("profeta: --replay of several .pfa programs: replay each agent's recording with its own program")
        return EXIT_USAGE
    loaded = []
    try:
        with load_time_limit(args.timeout):  # --timeout covers loading every program, a module's import included
            for name, path in specs:
                program = load_program(path, "{path} not run: {errors}", warnings=not args.quiet)
                if program is None:
                    return EXIT_LOAD
                loaded.append((agent_name(name, program, path), path, program))
    except LoadTimeLimit:
        return EXIT_LIMIT  # said by load_program
    if any(agent == ASL_SIDE for agent, _, _ in loaded) and (args.record or args.replay or args.trace_json):
        stderr(f"profeta: a .pfa agent named {ASL_SIDE}: its files would be the .asl agents' ones; give it another name")
        return EXIT_USAGE
    tools = None
    if asl_specs:  # --trace, --trace-json, --record, --replay of the .asl side (its files: {name} = asl)
        from .run_asl_tools import AslRunTools

        tools = AslRunTools.prepare(_asl_side(args))
        if tools is None:
            return EXIT_LOAD
        tools.gateway, tools.pfa = "bus", {agent: program_digest(path) for agent, path, _ in loaded}
    if args.replay:
        from .run_mixed import replay_mixed

        return replay_mixed(args, loaded, asl_specs, tools)
    virtual = args.virtual if args.virtual is not None else any(uses_virtual_time(p) for _, _, p in loaded)
    if networked and virtual:
        stderr(VIRTUAL_REFUSAL)
        return EXIT_USAGE
    system = System(VirtualClock() if virtual else RealClock())
    if networked:
        system.bus = zenoh_transport(args, [agent for agent, _, _ in loaded], bus=True, wake=system.wake)
        if system.bus is None:
            return EXIT_USAGE
    jason = None
    if asl_specs:
        jason = load_asl(args, asl_specs, clock=system.clock)
        if jason is None:
            return EXIT_LOAD
    base = make_reporter(args.quiet, args.verbose)
    if args.fail_fast:
        base = FailFast(base)
        base.attach(system.stop)
    closers: list[Callable[[], None]] = []
    recorders: list = []  # (engine, recorder): each end line says how the run ended for its agent
    joined: dict = {}  # --trace-json without {name}: the one file the agents share
    try:
        for agent, path, program in loaded:
            def report(d: Diagnostic, agent: str = agent) -> None:
                base(dataclasses.replace(d, message=f"[{agent}] {d.message}"))

            engine = build_engine(program, clock=system.clock, reporter=report, load=False, default=False, name=agent,
                                  cycle_time_limit=args.cycle_time_limit, cycle_step_limit=args.cycle_step_limit)
            engine.output_prefix = f"[{agent}] "
            if not trace_engine(args, engine, agent, closers, joined):
                return EXIT_USAGE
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
                recorders.append((engine, recorder))
            try:
                system.add(engine)
            except ValueError as exc:
                stderr(f"profeta: {exc}")
                return EXIT_USAGE
            except Exception as exc:  # the session: a bad endpoint, a port in use, a router that refused
                if not networked:
                    raise
                return open_failed(args, exc)
        if jason is not None:
            from ..asl.bridge import Bridge

            try:
                Bridge(jason, lambda name: system.bus, wake=system.wake)
            except ValueError as exc:  # a Jason agent named as a .pfa one
                stderr(f"profeta: {exc}")
                return EXIT_USAGE
            system.add_member(jason)
            failed = tools.start(jason, asl_specs)  # after the bridge: the recording keeps what passes it
            if failed is not None:
                return failed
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
                if getattr(args, "inspect", None) is not None:  # the run in the inspector's thread (run_inspect.py)
                    from .run_inspect import run_inspected

                    outcome = run_inspected(args, system, {agent: path for agent, path, _ in loaded}, signals,
                                            dict(max_cycles=limits["max_cycles"], until=args.until,
                                                 wall_timeout=limits["wall_timeout"]))
                    if isinstance(outcome, int):
                        return outcome
                else:
                    # Over the network, not idle when nothing is left to do (a peer can still speak).
                    outcome = system.run(max_rounds=limits["max_cycles"], until=args.until,
                                         wall_timeout=limits["wall_timeout"],
                                         stop_when_idle=args.until_idle or not networked)
            finally:
                signals.disarm()
                system.shutdown(signals.reason())
        outcome = signalled_outcome(outcome, signals)
        for engine, recorder in recorders:  # (an agent that halted ended so, whatever stopped the others)
            recorder.outcome = "halted" if engine.halted else outcome.value
        if isinstance(base, FailFast) and base.failed and signals.signum is None:
            stderr(FAIL_FAST_LINE)  # (a system stopped reads as a time limit to fleet_outcome)
            code = EXIT_FINDINGS
        else:
            code = _exit_code(outcome, system, limits["max_cycles"], signals)
        if tools is not None:  # the .asl side's recording ends with the run's outcome and exit status
            tools.finish(outcome.value, code)
        return code
    finally:
        close_all(closers)
        if tools is not None:
            close_all(tools.closers)


def _exit_code(outcome: Any, system: Any, max_cycles: int | None, signals: Any) -> int:
    """A mixed run's exit status, and what it says on stderr of a run that did not end by itself."""
    stopped = signal_exit(signals)
    if stopped is not None:
        return stopped
    line, code = fleet_outcome(outcome, system, max_cycles)
    if line is not None:
        stderr(line)
    return code


def fleet_outcome(outcome: Any, system: Any, max_cycles: int | None) -> tuple[str | None, int]:
    """How a system's run ended: the line to say (None: nothing) and the exit status (also a lock-step fleet's)."""
    from ..engine.machine import RunResult

    if outcome is RunResult.HALTED:
        return None, system.exit_status()
    if outcome is RunResult.IDLE:
        halted = [a.name for a in system.agents if a.halted]
        waiting = [a.name for a in system.agents if not a.halted]
        line = None
        if waiting:  # (Jason's agents, like Jason's, end quietly when nothing is left)
            line = (f"profeta: nothing more can happen: {', '.join(waiting)} wait{'s' if len(waiting) == 1 else ''} "
                    f"for input that cannot come" + (f" ({', '.join(halted)} halted)" if halted else ""))
        return line, system.exit_status()
    if outcome is RunResult.CYCLE_LIMIT:
        return f"profeta: stopped after {max_cycles} rounds without every agent halting", EXIT_LIMIT
    return "profeta: time limit reached before every agent halted", EXIT_LIMIT


def _asl_side(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` as the .asl agents' tools take them: their files are the paths with ``{name}`` = ``asl``."""
    side = argparse.Namespace(**vars(args))
    for key in ("record", "replay", "trace_json"):
        if getattr(side, key):
            setattr(side, key, getattr(side, key).replace("{name}", ASL_SIDE))
    return side


def _run_asl_over_zenoh(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
    """``profeta run --listen tcp/127.0.0.1:7447 seller.asl``: Jason agents over Zenoh (R32).

    Every agent of the files (a ``.mas2j``'s too) is a node of the fleet under
    its own name, on one Zenoh session; they talk among themselves in this
    process. With ``--replay`` no session is opened: what came from the other
    processes is the recording's.
    """
    from ..agents.system import System
    from ..agents.zenoh import zenoh_available
    from ..asl.bridge import Bridge
    from ..core.clock import RealClock, VirtualClock
    from ..engine.machine import RunResult
    from ..launch.signals import SignalStop
    from .run_asl_tools import AslRunTools

    if any(not is_asl(path) for _, path in specs):
        stderr("profeta: with --listen/--connect, .asl files run together in one process and a .pfa program in its "
               "own: run each .pfa agent as its own profeta run")
        return EXIT_USAGE
    if args.name is not None and len(specs) != 1:
        stderr("profeta: --name names one agent: with several files, name each NAME=file.asl")
        return EXIT_USAGE
    if not args.replay and args.virtual:
        stderr(ASL_REFUSAL)
        return EXIT_USAGE
    if not args.replay and not zenoh_available():
        stderr('profeta: --listen/--connect/--router need the zenoh extra: pip install "profeta_lang[zenoh]"')
        return EXIT_USAGE
    tools = AslRunTools.prepare(args)
    if tools is None:
        return EXIT_LOAD
    tools.gateway = "zenoh"
    if args.name is not None:
        specs = [(args.name, specs[0][1])]
    virtual = tools.virtual if tools.recording is not None else bool(args.virtual)
    system = System(VirtualClock() if virtual or tools.recording is not None else RealClock())
    jason = load_asl(args, specs, clock=system.clock)
    if jason is None:
        return EXIT_LOAD
    if tools.recording is not None:
        return _replay_over_zenoh(tools, jason, specs, system.clock)
    transport = zenoh_transport(args, list(jason.agents), nodes=True)
    if transport is None:
        return EXIT_USAGE
    try:
        Bridge(jason, lambda _: transport, wake=system.wake)
    except Exception as exc:  # a bad endpoint, a port in use, a router that refused: said in one line
        return open_failed(args, exc)
    system.add_member(jason)
    failed = tools.start(jason, specs)
    if failed is not None:
        jason.shutdown()
        return failed
    with SignalStop(system) as signals:
        signals.arm_timeout(args.timeout)
        try:
            # Not idle when nothing is left to do (a message can still come from a peer), unless --until-idle.
            outcome = system.run(max_rounds=args.max_cycles, until=args.until, wall_timeout=args.timeout,
                                 stop_when_idle=args.until_idle)
        finally:
            signals.disarm()
            system.shutdown(signals.reason())
    code = signal_exit(signals)
    outcome = signalled_outcome(outcome, signals)  # the recording says the run was terminated, not just stopped
    if code is None:
        code = system.exit_status()
        if outcome not in (RunResult.HALTED, RunResult.IDLE):
            stderr("profeta: stopped after the cycle limit" if outcome is RunResult.CYCLE_LIMIT else
                   "profeta: time limit reached before .stopMAS")
            code = EXIT_LIMIT
    return tools.finish(outcome.value, code)


def _replay_over_zenoh(tools: Any, jason: Any, specs: list[tuple[str | None, str]], clock: Any) -> int:
    """The Zenoh run of ``jason`` re-run from ``tools.recording``, with no session opened; the exit status."""
    import sys

    from ..replay.asl_gateway import replay_rounds
    from .commands import EXIT_INTERRUPTED, EXIT_OK

    failed = tools.start(jason, specs)
    if failed is not None:
        return failed
    try:
        replay_rounds(jason, tools.recording, [], clock)
    except KeyboardInterrupt:
        return tools.finish("interrupted", EXIT_INTERRUPTED)
    except tools.stops() as exc:
        return tools.stopped(exc)
    finally:
        jason.shutdown()
    sys.stdout.flush()
    end = tools.recording.end
    return tools.finish("replayed", int(end.get("exit", EXIT_OK)) if end is not None else EXIT_OK)
