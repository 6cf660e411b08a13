"""The ``profeta`` command: ``run``, ``check``, ``fmt``, ``graph``, ``repl`` and ``lsp`` for ``.pfa`` programs.

Subcommands are registered in :data:`COMMANDS` (name -> (configure, handler)),
so new ones plug in without touching the others. ``run --trace``,
``--trace-json``, ``--record`` and ``--replay`` are described in
``docs/trace.md``, ``repl`` in ``docs/repl.md``.

Exit codes:

==== =====================================================================
0    ``run``: the program called ``halt()`` (``halt(N)`` exits with N), or went idle with ``--until-idle``;
     ``check``/``fmt``: nothing to report; ``graph``, ``repl``: done
1    ``check``: errors found; ``fmt --check``: a file would change
2    wrong command line
3    the program could not be loaded (syntax or semantic errors, import failures)
4    runtime abort: the engine stopped on an unexpected exception
124  ``run``: a cycle or wall-time limit was reached before ``halt()``
130  interrupted (Ctrl-C, SIGINT)
143  terminated (SIGTERM): the program stopped and its files were finished, as on Ctrl-C
==== =====================================================================
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import traceback
from pathlib import Path
from typing import Any, Callable

from ..core.errors import Diagnostic, Severity
from ..core.faults import describe
from ..core.report import render

__all__ = [
    "main", "COMMANDS", "EXIT_OK", "EXIT_FINDINGS", "EXIT_USAGE", "EXIT_LOAD", "EXIT_ABORT", "EXIT_LIMIT",
    "EXIT_INTERRUPTED", "EXIT_TERMINATED",
]

EXIT_OK = 0
EXIT_FINDINGS = 1
EXIT_USAGE = 2
EXIT_LOAD = 3
EXIT_ABORT = 4
EXIT_LIMIT = 124
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143

Handler = Callable[[argparse.Namespace], int]
COMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None], Handler]] = {}


def command(name: str, help: str, configure: Callable[[argparse.ArgumentParser], None]) -> Callable:
    """Register subcommand ``name``: decorate ``handler(args) -> exit code``; ``configure`` adds its options."""

    def wrap(handler: Handler) -> Handler:
        COMMANDS[name] = (help, configure, handler)
        return handler

    return wrap


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("profeta_lang")
    except Exception:
        from .. import __version__

        return __version__


# ---------------------------------------------------------------- output


def _stderr(text: str) -> None:
    sys.stderr.write(text + "\n")
    sys.stderr.flush()


def _count(diags: list[Diagnostic]) -> tuple[int, int]:
    errors = sum(1 for d in diags if d.severity is Severity.ERROR)
    warnings = sum(1 for d in diags if d.severity is Severity.WARNING)
    return errors, warnings


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _diag_json(d: Diagnostic) -> dict:
    s = d.span
    return {
        "file": s.file if s else None,
        "line": s.line if s else None,
        "column": s.column if s else None,
        "end_line": s.end_line if s else None,
        "end_column": s.end_column if s else None,
        "severity": d.severity.value,
        "message": d.message,
        "hint": d.hint,
        "code": d.code,
    }


def _render_coloured(d: Diagnostic) -> str:
    """:func:`render` with ANSI colours (through rich): severity, caret and hint stand out."""
    from rich.console import Console
    from rich.text import Text

    colour = {"error": "bold red", "warning": "bold yellow", "note": "bold cyan"}[d.severity.value]
    lines = render(d).split("\n")
    out = Text()
    head = lines[0]
    marker = f"{d.severity.value}:"
    before, _, after = head.partition(marker)
    out.append(before, style="bold")
    out.append(marker, style=colour)
    out.append(after, style="bold")
    for line in lines[1:]:
        out.append("\n")
        if line.strip() and set(line.strip()) == {"^"}:
            out.append(line, style=colour)
        elif line.startswith("  hint:"):
            out.append("  hint:", style="bold cyan")
            out.append(line[len("  hint:"):])
        else:
            out.append(line)
    console = Console(force_terminal=True, color_system="standard", width=10_000, highlight=False)
    with console.capture() as cap:
        console.print(out, end="")
    return cap.get()


_sources: dict[str, str] = {}
"""Resolved path -> the text to compile instead of that file's, for the command being run (:func:`main`)."""


def _compile(path: str, *, run_imports: bool = True):
    from ..pfa import compile_file

    return compile_file(path, run_imports=run_imports, overrides=_sources)


_IMPORT_HELP = ("import the Python modules the files name (their top-level code runs) and evaluate `if` "
                "conditions; by default the modules are only read")


def _load(path: str, refusal: str, *, warnings: bool, run_imports: bool = True):
    """Compile ``path`` for a command, reporting its diagnostics; the program, or None on errors.

    ``refusal`` is the last line said when it has errors, with ``{path}`` and ``{errors}``.
    """
    if not Path(path).is_file():
        _stderr(f"profeta: no such file: {path}")
        return None
    if Path(path).suffix == ".py":
        _stderr(f"profeta: {path} is a Python program: run it with `python {path}` (profeta takes .pfa files)")
        return None
    result = _compile(path, run_imports=run_imports)
    for d in result.diagnostics:
        if d.severity is Severity.ERROR or warnings:
            _stderr(render(d))
    if result.program is None:
        errors, _ = _count(result.diagnostics)
        _stderr("profeta: " + refusal.format(path=path, errors=_plural(errors, "error")))
        return None
    return result.program


# ---------------------------------------------------------------- check


def _configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".pfa files (or folders of them) to check")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default: text)")
    p.add_argument("--werror", action="store_true", help="treat warnings as errors (exit 1)")
    p.add_argument("--no-warnings", action="store_true", help="report errors only")
    p.add_argument("--import", dest="run_imports", action="store_true", help=_IMPORT_HELP)
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto",
                   help="colour the text output (default: when writing to a terminal)")


def _seen_key(d: Diagnostic) -> tuple:
    """What makes two findings the same one: the same words at the same place of the same file."""
    s = d.span
    where = (str(Path(s.file).resolve()), s.line, s.column) if s is not None else None
    return d.severity, d.message, where, d.code


@command("check", "find mistakes in .pfa files without running them", _configure_check)
def cmd_check(args: argparse.Namespace) -> int:
    """Report the findings of each file; a file another includes is checked through it (:mod:`.pfa.fragment`)."""
    from ..pfa.compile.fragment import check_file

    everything: list[Diagnostic] = []
    reported: set[tuple] = set()
    through: dict[str, str] = {}
    files: list[str] = []
    for path in args.files:
        if Path(path).is_dir():
            files.extend(str(p) for p in sorted(Path(path).rglob("*.pfa")))
        else:
            files.append(path)
    for path in files:
        if not Path(path).is_file():
            everything.append(Diagnostic(Severity.ERROR, f"no such file: {path}", None, None, "io"))
            continue
        checked = check_file(path, run_imports=args.run_imports, overrides=_sources)
        if checked.includer is not None:
            through[path] = checked.includer
            _stderr(f"profeta: {path}: checked as included by {checked.includer}")
        for d in checked.diagnostics:
            seen = _seen_key(d)
            if seen not in reported:  # a finding in an included file, found again when that file is checked
                reported.add(seen)
                everything.append(d)
    if args.no_warnings:
        everything = [d for d in everything if d.severity is Severity.ERROR]
    errors, warnings = _count(everything)
    if args.format == "json":
        payload = {
            "files": files,
            "included_by": through,
            "diagnostics": [_diag_json(d) for d in everything],
            "errors": errors,
            "warnings": warnings,
        }
        sys.stdout.write(json.dumps(payload, indent=2) + "\n")
    else:
        colour = args.color == "always" or (args.color == "auto" and sys.stdout.isatty() and "NO_COLOR" not in os.environ)
        show = _render_coloured if colour else render
        for d in everything:
            sys.stdout.write(show(d) + "\n")
        if everything:
            sys.stdout.write(f"{_plural(errors, 'error')}, {_plural(warnings, 'warning')}\n")
    sys.stdout.flush()
    if errors or (args.werror and warnings):
        return EXIT_FINDINGS
    return EXIT_OK




# ---------------------------------------------------------------- run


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
    p.add_argument("--max-cycles", type=int, default=None, metavar="N", help="stop after N cycles")
    p.add_argument("--timeout", type=float, default=None, metavar="SECONDS", help="stop after SECONDS of wall time")
    p.add_argument("--until", type=float, default=None, metavar="T", help="stop when the engine clock reaches T")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--virtual-time", dest="virtual", action="store_true", default=None,
                       help="run on a virtual clock (the default when the program says `option virtual_time = True`)")
    clock.add_argument("--real-time", dest="virtual", action="store_false", help="run on the real clock")
    p.add_argument("--until-idle", action="store_true", help="stop (exit 0) when nothing is left to do")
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
    p.add_argument("--no-sensors", action="store_true",
                   help="with --replay: do not build the program's sensors at all (by default they are "
                        "polled, so a simulated world moves on, but what they return is replaced by the recording)")


def _make_reporter(quiet: bool, verbose: bool = False) -> Callable[[Diagnostic], None]:
    """The run's reporter: errors always, warnings unless ``quiet``, handled failures and tracebacks with ``verbose``."""
    from ..core.report import StderrReporter

    return StderrReporter(verbose=verbose, quiet=quiet)


def _trace_printer() -> Callable[[Any], None]:
    from ..views.trace import TextTrace

    return TextTrace(_stderr, diagnostics=False)  # the reporter prints them, with the caret


def _open_output(path: str, what: str):
    try:
        if path.endswith(".gz"):
            import gzip

            return gzip.open(path, "wt", encoding="utf-8")
        return open(path, "w", encoding="utf-8")
    except OSError as exc:
        _stderr(f"profeta: cannot write the {what} {path}: {exc.strerror or exc}")
        return None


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


@command("run", "load, check and run a .pfa program (several: a multi-agent system)", _configure_run)
def cmd_run(args: argparse.Namespace) -> int:
    specs = _agent_specs(args.files)
    if len(specs) > 1:
        return _run_system(args, specs)
    name, args.file = specs[0]
    args.name = args.name or name
    return _run_one(args)


def _run_system(args: argparse.Namespace, specs: list[tuple[str | None, str]]) -> int:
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
            _stderr(f"profeta: {flag} takes one program; with several, they run as one system in this process")
            return EXIT_USAGE
    if args.record and "{name}" not in args.record:
        _stderr("profeta: with several programs, --record needs {name} in the path (run-{name}.jsonl): one file an agent")
        return EXIT_USAGE
    loaded = []
    for name, path in specs:
        program = _load(path, "{path} not run: {errors}", warnings=not args.quiet)
        if program is None:
            return EXIT_LOAD
        loaded.append((_agent_name(name, program, path), path, program))
    virtual = args.virtual if args.virtual is not None else any(uses_virtual_time(p) for _, _, p in loaded)
    system = System(VirtualClock() if virtual else RealClock())
    base = _make_reporter(args.quiet, args.verbose)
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

                engine.add_observer(TextTrace(lambda line, a=agent: _stderr(f"[{a}] {line}"), diagnostics=False))
            if args.record:
                from ..replay import Recorder

                out = _open_output(args.record.replace("{name}", agent), "recording")
                if out is None:
                    return EXIT_USAGE
                closers.append(out.close)
                recorder = Recorder(out, engine, program=path, agent=agent,
                                    clock="virtual" if virtual else "real", source_sha1=_source_digest(path))
                closers.insert(0, recorder.close)
                engine.add_observer(recorder)
            try:
                system.add(engine)
            except ValueError as exc:
                _stderr(f"profeta: {exc}")
                return EXIT_USAGE
        for (_, path, program), engine in zip(loaded, system.agents):
            try:
                engine.load(program)
            except Exception as exc:
                _stderr(f"profeta: {path}: loading the program failed: {describe(exc)}")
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
        _close_all(closers)
    stopped = _signal_exit(signals)
    if stopped is not None:
        return stopped
    if outcome is RunResult.HALTED:
        return system.exit_status()
    if outcome is RunResult.IDLE:
        halted = [a.name for a in system.agents if a.halted]
        waiting = [a.name for a in system.agents if not a.halted]
        _stderr(f"profeta: nothing more can happen: {', '.join(waiting)} wait{'s' if len(waiting) == 1 else ''} for "
                f"input that cannot come" + (f" ({', '.join(halted)} halted)" if halted else ""))
        return system.exit_status()
    if outcome is RunResult.CYCLE_LIMIT:
        _stderr(f"profeta: stopped after {limits['max_cycles']} rounds without every agent halting")
    else:
        _stderr("profeta: time limit reached before every agent halted")
    return EXIT_LIMIT


def _agent_name(given: str | None, program: Any, path: str) -> str:
    """An agent's name: the command line's, else the program's ``option name``, else the file's stem."""
    return given or str(program.options.get("name") or Path(path).stem)


def _run_one(args: argparse.Namespace) -> int:
    from ..launch.build import build_engine

    path = args.file
    program = _load(path, "{path} not run: {errors}", warnings=not args.quiet)
    if program is None:
        return EXIT_LOAD
    options = dict(program.options)
    recording = None
    if args.no_sensors and not args.replay:
        _stderr("profeta: --no-sensors goes with --replay")
        return EXIT_USAGE
    if args.replay:
        from ..replay import ReplayError, load_recording

        try:
            recording = load_recording(args.replay)
        except ReplayError as exc:
            _stderr(f"profeta: {exc.message}")
            return EXIT_LOAD
        if not args.quiet:
            for warning in recording.warnings:
                _stderr(f"profeta: warning: {warning}")
    # The program's options (clock, poll period, watchdog) as every runner applies them
    # (launch.py); build_engine also makes it PROFETA's engine, for the paper's
    # PROFETA.assert_belief(...) in the program's actions.
    engine = build_engine(program, virtual=True if recording is not None else args.virtual,
                          reporter=_make_reporter(args.quiet, args.verbose), load=False,
                          cycle_time_limit=args.cycle_time_limit, cycle_step_limit=args.cycle_step_limit,
                          name=_agent_name(args.name, program, path))
    from ..launch.signals import SignalStop

    if (args.listen or args.connect) and recording is None:
        from ..agents.zenoh import ZenohTransport, zenoh_available

        if not zenoh_available():
            _stderr('profeta: --listen/--connect need the zenoh extra: pip install "profeta_lang[zenoh]"')
            return EXIT_USAGE
        try:
            engine.connect(ZenohTransport(args.listen, args.connect, args.fleet))
        except Exception as exc:  # a bad endpoint, a port in use: said in one line
            _stderr(f"profeta: cannot open the Zenoh session: {describe(exc)}")
            return EXIT_USAGE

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
            engine.shutdown()  # stop() hooks, threads (R20)
            _close_all(closers)
    stopped = _signal_exit(signals)
    return code if stopped is None else stopped


def _close_all(closers: list[Callable[[], None]]) -> None:
    """Finish the recording and trace files, whatever went wrong before."""
    for close in closers:
        try:
            close()
        except Exception:
            pass


def _signal_exit(signals: Any) -> int | None:
    """After a run: the exit code of the SIGINT or SIGTERM that stopped it (said in one line), or None."""
    from ..launch.signals import SignalStop, exit_code_for

    sys.stdout.flush()
    if signals.signum not in SignalStop._HANDLED:
        return None
    _stderr("profeta: interrupted" if signals.signum == signal.SIGINT else "profeta: terminated (SIGTERM)")
    return exit_code_for(signals.signum)


def _run_engine(args: argparse.Namespace, engine: Any, program: Any, options: dict, recording: Any, closers: list,
                signals: Any) -> int:
    """Load and run (or replay); the exit code. ``signals`` is the :class:`~profeta_lang.launch.signals.SignalStop` in force."""
    from ..engine.machine import RunResult
    from ..launch.build import run_limits

    path = args.file
    if args.trace_json:
        from ..views.trace import JsonTrace

        out = _open_output(args.trace_json, "trace")
        if out is None:
            return EXIT_USAGE
        closers.append(out.close)
        engine.add_observer(JsonTrace(out))
    if args.record:
        from ..replay import Recorder

        out = _open_output(args.record, "recording")
        if out is None:
            return EXIT_USAGE
        closers.append(out.close)
        recorder = Recorder(out, engine, program=path, clock="virtual" if engine.clock.virtual else "real",
                            source_sha1=_source_digest(path))
        closers.insert(0, recorder.close)
        engine.add_observer(recorder)
    if recording is not None:
        return _replay(args, engine, program, recording, signals)
    try:
        engine.load(program)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED
    except Exception as exc:
        _stderr(f"profeta: {path}: loading the program failed: {type(exc).__name__}: {exc}")
        if args.verbose:
            traceback.print_exc()
        return EXIT_LOAD
    limits = run_limits(program, max_cycles=args.max_cycles, wall_timeout=args.timeout)
    max_cycles, timeout = limits["max_cycles"], limits["wall_timeout"]
    signals.arm_timeout(timeout)
    try:
        outcome = engine.run(
            max_cycles=max_cycles, until=args.until, wall_timeout=timeout, stop_when_idle=args.until_idle
        )
    except KeyboardInterrupt:
        outcome = RunResult.INTERRUPTED
    except BaseException as exc:  # noqa: BLE001 - an engine bug: said in one line, the files still finished
        _stderr(f"profeta: runtime abort: {describe(exc)}")
        if args.verbose:
            traceback.print_exc()
        return EXIT_ABORT
    signals.disarm()
    sys.stdout.flush()
    if signals.signum == signal.SIGALRM:  # the wall-clock limit, reached inside user code that blocked
        outcome = RunResult.TIME_LIMIT
    elif signals.signum == signal.SIGTERM:
        outcome = RunResult.TERMINATED
    elif signals.signum is not None:
        outcome = RunResult.INTERRUPTED
    if args.record:
        recorder.outcome = outcome.value
    if args.record and getattr(recorder, "unrecorded", 0):
        _stderr(f"profeta: warning: {recorder.unrecorded} input(s) or reading(s) held values a recording cannot keep; "
                "they were not recorded")
    if outcome is RunResult.HALTED:
        return int(getattr(engine, "exit_status", 0) or 0)  # halt(N) chooses the code
    if outcome in (RunResult.IDLE, RunResult.STOPPED):
        return EXIT_OK
    if outcome in (RunResult.INTERRUPTED, RunResult.TERMINATED):
        return EXIT_TERMINATED if outcome is RunResult.TERMINATED else EXIT_INTERRUPTED  # said by cmd_run
    if outcome is RunResult.CYCLE_LIMIT:
        _stderr(f"profeta: stopped after {max_cycles} cycles without halt()")
    else:
        _stderr("profeta: time limit reached without halt()")
    return EXIT_LIMIT




def _source_digest(path: str) -> str | None:
    from ..replay import source_digest

    return source_digest(path)


def _replay(args: argparse.Namespace, engine: Any, program: Any, recording: Any, signals: Any) -> int:
    from ..replay import ReplayError, prepare_replay, replay

    try:
        prepare_replay(engine, program, recording, sensors=not args.no_sensors)
    except ReplayError as exc:
        _stderr(f"profeta: {exc.message}")
        return EXIT_LOAD
    except Exception as exc:
        _stderr(f"profeta: {args.file}: loading the program failed: {type(exc).__name__}: {exc}")
        return EXIT_LOAD
    recorded_digest = recording.header.get("source_sha1")
    if recorded_digest and recorded_digest != _source_digest(args.file):
        _stderr(f"profeta: warning: {args.file} changed since the recording was made; the replay may differ")
    if recording.unrecorded:
        _stderr(f"profeta: warning: the recording misses {recording.unrecorded} input(s) or reading(s) "
                "it could not keep; the replay may differ")
    try:
        halted = replay(engine, recording)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED  # said by cmd_run, with the signal's own code
    except BaseException as exc:  # noqa: BLE001
        _stderr(f"profeta: runtime abort: {describe(exc)}")
        return EXIT_ABORT
    sys.stdout.flush()
    if halted:
        return int(engine.exit_status or 0)
    ended = recording.outcome
    _stderr(f"profeta: replay: the recording ends after cycle {recording.last_cycle}"
            + (f" (the recorded run: {ended.replace('_', ' ')})" if ended else "")
            + (" (it is cut short)" if recording.truncated else ""))
    if recording.truncated:  # the recorded run went on: like a limit, not like an end
        return EXIT_LIMIT
    # End as the recorded run did, so that scripts see the same exit code.
    return {"cycle_limit": EXIT_LIMIT, "time_limit": EXIT_LIMIT, "interrupted": EXIT_INTERRUPTED,
            "terminated": EXIT_TERMINATED}.get(ended or "", EXIT_OK)


# ---------------------------------------------------------------- graph


def _configure_graph(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE.pfa", help="the program")
    p.add_argument("--format", choices=("mermaid", "dot"), default=None,
                   help="output format (default: from the -o file's extension, else mermaid)")
    p.add_argument("-o", "--output", metavar="FILE", action="append", default=None,
                   help="write to FILE instead of stdout (.dot/.gv: Graphviz DOT; anything else: Mermaid, "
                        "unless --format says); give it twice for both: -o stages.mmd -o stages.dot")
    p.add_argument("--import", dest="run_imports", action="store_true", help=_IMPORT_HELP)


@command("graph", "write the stage diagram of a .pfa program (Mermaid or Graphviz DOT)", _configure_graph)
def cmd_graph(args: argparse.Namespace) -> int:
    from ..views.graph import stage_graph, to_dot, to_mermaid

    path = args.file
    program = _load(path, "{path}: no diagram: {errors}", warnings=False, run_imports=args.run_imports)
    if program is None:
        return EXIT_LOAD
    graph = stage_graph(program)

    def text_for(target: str | None) -> str:
        fmt = args.format
        if fmt is None:
            fmt = "dot" if target and Path(target).suffix in (".dot", ".gv") else "mermaid"
        return to_dot(graph, Path(path).stem) if fmt == "dot" else to_mermaid(graph)

    if not args.output:
        sys.stdout.write(text_for(None))
        return EXIT_OK
    for target in args.output:
        try:
            Path(target).write_text(text_for(target), encoding="utf-8")
        except OSError as exc:
            _stderr(f"profeta: cannot write {target}: {exc.strerror or exc}")
            return EXIT_USAGE
    return EXIT_OK


# ---------------------------------------------------------------- compile


def _configure_compile(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE.pfa", help="the program")
    p.add_argument("--show", action="store_true", help="print the Python code each plan is compiled to")
    p.add_argument("--import", dest="run_imports", action="store_true", help=_IMPORT_HELP)


@command("compile", "compile a .pfa program's plans to Python (--show prints the code; docs/compile.md)", _configure_compile)
def cmd_compile(args: argparse.Namespace) -> int:
    from ..engine.codegen import compile_program

    program = _load(args.file, "{path}: not compiled: {errors}", warnings=False, run_imports=args.run_imports)
    if program is None:
        return EXIT_LOAD
    text, summary = compile_program(program)
    if args.show:
        sys.stdout.write(text)
    sys.stdout.write(summary + "\n")
    return EXIT_OK


# ---------------------------------------------------------------- repl


def _configure_repl(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE.pfa", nargs="?", default=None, help="the program to load (default: none)")
    clock = p.add_mutually_exclusive_group()
    clock.add_argument("--virtual-time", dest="virtual", action="store_true", default=None,
                       help="run on a virtual clock (the default when the program says `option virtual_time = True`)")
    clock.add_argument("--real-time", dest="virtual", action="store_false", help="run on the real clock")
    p.add_argument("--record", metavar="FILE", default=None,
                   help="record the session's external input (for `profeta run --replay FILE`)")


@command("repl", "explore a program interactively: beliefs, goals, plans, intentions, step by step", _configure_repl)
def cmd_repl(args: argparse.Namespace) -> int:
    from ..repl import main as repl_main

    return repl_main(args.file, virtual=args.virtual, record=args.record)


# ---------------------------------------------------------------- lsp


@command("lsp", "run the .pfa language server on stdio (for editors; see docs/editors.md)", lambda p: None)
def cmd_lsp(args: argparse.Namespace) -> int:
    from ..lsp import main as lsp_main

    return lsp_main()


# ---------------------------------------------------------------- fmt


def _configure_fmt(p: argparse.ArgumentParser) -> None:
    p.add_argument("files", nargs="+", metavar="FILE", help=".pfa files to format in place")
    p.add_argument("--check", action="store_true", help="only report the files that would change (exit 1)")


@command("fmt", "rewrite .pfa files in canonical layout", _configure_fmt)
def cmd_fmt(args: argparse.Namespace) -> int:
    from ..pfa.syntax.fmt import format_text
    from ..pfa.syntax.source import BOM, read_source

    status = EXIT_OK
    for path in args.files:
        text, problems = read_source(path)
        errors = [d for d in problems if d.severity is Severity.ERROR]
        if text is None:
            for d in errors:
                _stderr(render(d) if d.span is not None else f"profeta: {d.message}")
            _stderr(f"profeta: {path} not formatted")
            status = EXIT_LOAD
            continue
        bom = BOM if Path(path).read_bytes()[:3] == BOM.encode("utf-8") else ""
        formatted, diags = format_text(text, path)
        if formatted is None:
            for d in diags:
                _stderr(render(d))
            _stderr(f"profeta: {path} not formatted: it does not parse")
            status = max(status, EXIT_LOAD) if status != EXIT_FINDINGS else EXIT_LOAD
            continue
        if formatted == text:
            continue
        if args.check:
            sys.stdout.write(f"{path}: would be reformatted\n")
            status = status or EXIT_FINDINGS
        else:
            Path(path).write_text(bom + formatted, encoding="utf-8")  # a BOM the file had stays
            sys.stdout.write(f"{path}: reformatted\n")
    return status




# ---------------------------------------------------------------- main


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every registered subcommand."""
    parser = argparse.ArgumentParser(
        prog="profeta",
        description="PROFETA: BDI programs for robots. Run, check and format .pfa plan files.",
    )
    parser.add_argument("--version", action="version", version=f"profeta {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (help_text, configure, _handler) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        configure(p)
    return parser


def main(argv: list[str] | None = None, *, sources: dict[str, str] | None = None) -> int:
    """Entry point of the ``profeta`` console script; returns the exit code.

    ``sources`` (for programs that call the CLI, not a flag) maps ``.pfa``
    paths to the text to use instead of those files' content, for every
    command: the reports name the real file, and its includes resolve from
    its folder. ``programs/ros2/forklift_agent.py`` runs ``forklift.pfa``
    with a few lines swapped so.
    """
    global _sources
    _sources = {str(Path(p).resolve()): text for p, text in (sources or {}).items()}
    try:
        return _main(argv)
    finally:
        _sources = {}


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code) if isinstance(exc.code, int) else EXIT_USAGE
    if not args.command:
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    handler = COMMANDS[args.command][2]
    try:
        return handler(args)
    except KeyboardInterrupt:
        _stderr("profeta: interrupted")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK


def _entry() -> None:  # pragma: no cover - console script shim
    sys.exit(main())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
