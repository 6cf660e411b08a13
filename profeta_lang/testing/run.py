"""Running a program in a test: :func:`run_program` and the :class:`Run` it returns.

``run_program("programs/cleaner.pfa", script=..., sensors=..., faults=...)``
compiles the program, applies its options exactly as ``profeta run`` does
(through :func:`profeta_lang.launch.build_engine`), wires in the scripted
sensors and faults, feeds the scripted input at its times, runs to the end
and returns a :class:`Run`: the outcome, what the program printed, the
diagnostics, and the trace records to assert on.
"""

from __future__ import annotations

import contextlib
import io
import time as _time
from collections import deque
from pathlib import Path
from typing import Any

from ..core import ir
from ..core.errors import Diagnostic, Severity
from ..core.report import render
from ..engine.machine import RunResult
from ..launch.build import build_engine, run_limits
from . import coverage as _coverage
from .conditions import Condition
from .faults import Fault, prepare
from .golden import normalise_paths
from .record import (
    ActionCall,
    Beliefs,
    Failure,
    PlanChoice,
    StageChange,
    TraceLog,
    plan_matches,
)
from .reported import Errors, reported
from .script import Input, ScriptError, parse_script

__all__ = ["LoadError", "Run", "run_program", "watch", "DEFAULT_WALL_TIMEOUT"]

#: Real seconds after which a test run stops when neither the test nor the program sets a limit.
DEFAULT_WALL_TIMEOUT = 60.0

class LoadError(Exception):
    """The program does not compile or does not load; the message has every diagnostic, rendered."""


class Run:
    """One finished (or watched) run and everything a test asks about it.

    Attributes:
        outcome: why the run ended (:class:`~profeta_lang.engine.RunResult`), None for a watched engine.
        exit_status: ``halt(N)``'s N (0 when it did not halt).
        output: what the program printed on stdout.
        diagnostics: every failure and warning reported, as :class:`~profeta_lang.core.errors.Diagnostic`.
        engine: the engine (its ``kb``, ``stage``, ``cycle``, ``clock`` as the run left them).
        program: the program that ran (with scripted sensors and faults in it).
        faults: the faults wired in; each one's ``fired`` lists when it went off.
        unapplied: scripted inputs whose time never came (the run ended first).
        log: the :class:`~profeta_lang.testing.record.TraceLog` behind the queries.
    """

    def __init__(self, engine: Any, log: TraceLog, program: ir.Program | None = None, *, outcome: RunResult | None = None,
                 output: str = "", diagnostics: list[Diagnostic] | None = None, faults: tuple = (),
                 unapplied: tuple = ()):
        self.engine = engine
        self.log = log
        self.program = program
        self.outcome = outcome
        self.output = output
        self.diagnostics = diagnostics if diagnostics is not None else []
        self.faults = tuple(faults)
        self.unapplied = tuple(unapplied)

    # ------------------------------------------------------------ outcome

    @property
    def halted(self) -> bool:
        """True when the program called ``halt()``."""
        return bool(self.engine.halted)

    @property
    def exit_status(self) -> int:
        """``halt(N)``'s N; what ``profeta run`` would exit with after a halt."""
        return int(self.engine.exit_status or 0)

    @property
    def time(self) -> float:
        """The engine clock at the end."""
        return self.engine.clock.now()

    @property
    def errors(self) -> Errors:
        """Every diagnostic reported, as a list of :class:`~profeta_lang.testing.reported.Reported`.

        Each has its ``message``, ``at`` (``file:line``) and ``plan``; ``str(run.errors)`` is
        every diagnostic rendered as ``profeta run`` prints them on stderr, and
        ``"words" in run.errors`` looks in that text.
        """
        return reported(self.diagnostics, self.log.where, self.log.failed_plans)

    # ------------------------------------------------------------ what happened

    def actions(self, name: str | None = None) -> list[ActionCall]:
        """The actions called (named ``name``), in order, each with its arguments, time and ``file:line``."""
        return [a for a in self.log.actions if name is None or a.name == name]

    def calls(self, name: str | None = None) -> list[str]:
        """The action calls as text, ``'drive_to("kitchen")'``, in order."""
        return [str(a) for a in self.actions(name)]

    def plans(self, selector: str | None = None) -> list[PlanChoice]:
        """The plans chosen, in order; ``selector`` (``file:line``, head or trigger) keeps one plan's."""
        return [p for p in self.log.plans if selector is None or plan_matches(p, selector)]

    def chose(self, selector: str) -> bool:
        """Whether the plan ``selector`` names was ever chosen."""
        return bool(self.plans(selector))

    @property
    def stages(self) -> list[StageChange]:
        """The stage changes, in order."""
        return list(self.log.stages)

    def entered(self, stage: str) -> list[float]:
        """The times the stage ``stage`` was entered."""
        return [s.time for s in self.log.stages if s.new == stage]

    @property
    def failures(self) -> list[Failure]:
        """The failures reported, in order (a failing goal's failure names the goal)."""
        return list(self.log.failures)

    def failed_goals(self) -> list[str]:
        """The goals that failed, as text (``'clean("office")'``), in order."""
        return [f.goal for f in self.log.failures if f.goal]

    @property
    def warnings(self) -> list[Failure]:
        """The warnings reported, in order."""
        return list(self.log.warnings)

    # ------------------------------------------------------------ beliefs

    @property
    def kb(self) -> Beliefs:
        """The beliefs at the end of the run."""
        return Beliefs(list(self.engine.kb), self.time)

    def kb_at(self, time: float) -> Beliefs:
        """The beliefs at virtual time ``time`` (after every change made then)."""
        return self.log.kb_at(time)

    # ------------------------------------------------------------ conditions

    def first(self, condition: Condition, *, after: float = 0.0, before: float | None = None) -> float | None:
        """The first time in ``[after, before]`` at which ``condition`` is true, or None."""
        found = condition.first(self.log, after, before)
        return None if found is None else found[0]

    def eventually(self, condition: Condition, *, within: float | None = None, after: float = 0.0) -> float:
        """Assert that ``condition`` becomes true at most ``within`` seconds after ``after``; return when.

        Raises AssertionError saying when it did happen, if it did.
        """
        end = None if within is None else after + within
        found = condition.first(self.log, after, end)
        if found is not None:
            return found[0]
        window = f"within {within:g} s after t={after:g}" if within is not None else f"after t={after:g}"
        later = condition.first(self.log, after, None) if within is not None else None
        when = (f"it happened first at t={later[0]:g} ({later[1]}), {later[0] - end:g} s too late" if later
                else f"it never happened (the run ended at t={self.time:g}, {self.outcome.value if self.outcome else 'watched'})")
        raise AssertionError(f"expected {condition} {window}: {when}")

    def never(self, condition: Condition, *, within: float | None = None, after: float = 0.0) -> None:
        """Assert that ``condition`` is never true from ``after`` (for ``within`` seconds, or to the end)."""
        end = None if within is None else after + within
        found = condition.first(self.log, after, end)
        if found is not None:
            window = f" within {within:g} s" if within is not None else ""
            raise AssertionError(f"expected never {condition}{window} after t={after:g}: at t={found[0]:g}, {found[1]}")

    # ------------------------------------------------------------ text

    def trace_text(self) -> str:
        """The readable trace (as ``profeta run --trace`` prints it), file paths reduced to their names.

        Needs ``run_program(..., trace=True)``.
        """
        if not self.log.text:
            raise ValueError("run the program with trace=True to keep its trace text")
        return normalise_paths("\n".join(self.log.lines) + "\n")

    def __repr__(self) -> str:
        how = self.outcome.value if self.outcome else "watched"
        return f"<Run {how} at t={self.time:g}, cycle {self.engine.cycle}, {len(self.log.actions)} action calls>"


# ---------------------------------------------------------------- running


def _compile(source: Any) -> tuple[ir.Program, Any]:
    if isinstance(source, ir.Program):
        return source, None
    # Imported here, not at the top: pytest imports the plugin (and so this module) in every
    # session of a user who has the package installed, and the .pfa compiler is the heavy part.
    from ..pfa import compile_file

    path = Path(source)
    if not path.is_file():
        raise LoadError(f"no such file: {source}")
    compiled = compile_file(str(path))
    if compiled.program is None:
        errors = [d for d in compiled.diagnostics if d.severity is Severity.ERROR]
        raise LoadError("\n".join(render(d) for d in errors) + f"\n{source} not run: {len(errors)} error(s)")
    return compiled.program, compiled


def _drive(engine: Any, inputs: list[Input], *, until: float | None, max_cycles: int | None,
           wall_timeout: float | None, stop_when_idle: bool) -> tuple[RunResult, list[Input]]:
    """Run ``engine``, handing it each input when the clock reaches its time; the outcome and the inputs left."""
    clock = engine.clock
    start_cycle = engine.cycle
    wall_end = None if wall_timeout is None else _time.monotonic() + wall_timeout
    pending = deque(inputs)

    def limits(to: float | None) -> dict:
        return {
            "max_cycles": None if max_cycles is None else max(0, max_cycles - (engine.cycle - start_cycle)),
            "wall_timeout": None if wall_end is None else max(0.0, wall_end - _time.monotonic()),
            "until": to,
            "stop_when_idle": stop_when_idle,
        }

    while pending:
        t = pending[0].time
        if until is not None and t > until:
            break
        if clock.now() < t:
            outcome = engine.run(**limits(t))
            if outcome is RunResult.IDLE:  # nothing to do before the next input: let its time come
                if clock.virtual:
                    clock.advance_to(t)
                else:
                    clock.sleep(t - clock.now())
            elif outcome is not RunResult.TIME_LIMIT or clock.now() < t:
                return outcome, list(pending)  # halted, stopped, out of cycles or of wall time
        while pending and pending[0].time <= clock.now() + 1e-9:
            pending.popleft().apply(engine)
    return engine.run(**limits(until)), list(pending)


def run_program(
    program: Any,
    *,
    script: Any = None,
    sensors: dict[str, Any] | None = None,
    faults: tuple[Fault, ...] | list[Fault] = (),
    until: float | None = None,
    max_cycles: int | None = None,
    wall_timeout: float | None = None,
    virtual: bool | None = None,
    stop_when_idle: bool | None = None,
    trace: bool = False,
    capture: bool = True,
) -> Run:
    """Compile, load and run ``program`` (a ``.pfa`` path or an ``ir.Program``) for a test; a :class:`Run`.

    The program's options (clock, poll period, max cycles, wall timeout) are
    applied as ``profeta run`` applies them; the keywords override them.

    Args:
        script: scripted input (:func:`~profeta_lang.testing.script.parse_script`), e.g.
            ``["at 2.0: +obstacle()", "at 5: !dock()"]``.
        sensors: sensor class name -> scripted readings ``[(time, "b(1)"), ...]``, a sensor
            factory, or None to leave the sensor out.
        faults: :func:`~profeta_lang.testing.faults.fail_action` / ``raise_in_sensor`` faults.
        until: stop when the engine clock reaches this time.
        max_cycles, wall_timeout: as ``profeta run --max-cycles/--timeout``. With no
            limit at all, :data:`DEFAULT_WALL_TIMEOUT` real seconds stop a run that never ends.
        virtual: force a virtual (True) or real (False) clock; None: the program's option.
        stop_when_idle: end (outcome IDLE) when nothing is left to do and no sensor could
            change that (``profeta run --until-idle``); scripted input still to come is waited
            for. Default: True, unless ``until`` is given (then the clock runs to ``until``).
        trace: keep the readable trace (:meth:`Run.trace_text`) for golden files.
        capture: keep what the program prints in :attr:`Run.output` instead of letting it through.

    Raises:
        LoadError: the program does not compile, or building its sensors failed.
        ScriptError: a bad scripted line, reading or pattern, or a sensor/action the program has not.
    """
    prog, _compiled = _compile(program)
    if stop_when_idle is None:
        stop_when_idle = until is None
    inputs = parse_script(script)
    faults = tuple(faults)
    prog = prepare(prog, sensors=sensors, faults=faults)
    diagnostics: list[Diagnostic] = []
    log = TraceLog(text=trace)
    observers: list = [log]
    cov = _coverage.active()
    if cov is not None:
        cov.add_program(prog)
        observers.append(cov)
    engine = build_engine(prog, virtual=virtual, reporter=diagnostics.append, observers=tuple(observers), load=False)
    limits = run_limits(prog, max_cycles=max_cycles, wall_timeout=wall_timeout)
    if limits["wall_timeout"] is None and limits["max_cycles"] is None and until is None:
        limits["wall_timeout"] = DEFAULT_WALL_TIMEOUT
    out = io.StringIO()
    with contextlib.redirect_stdout(out) if capture else contextlib.nullcontext():
        try:
            engine.load(prog)
        except ScriptError:
            raise
        except Exception as exc:
            raise LoadError(f"{program}: loading the program failed: {type(exc).__name__}: {exc}") from exc
        try:
            outcome, left = _drive(engine, inputs, until=until, stop_when_idle=stop_when_idle, **limits)
        finally:
            engine.shutdown()  # stop() hooks and threads, as at the end of `profeta run` (R20)
    return Run(engine, log, prog, outcome=outcome, output=out.getvalue(), diagnostics=diagnostics,
               faults=faults, unapplied=left)


def watch(engine: Any, *, trace: bool = False) -> Run:
    """Observe an engine built some other way (a DSL program): the returned :class:`Run` fills in as it runs.

    Call it before the engine runs; its ``outcome`` stays None and its
    ``output`` empty (capture stdout yourself). Counted by plan coverage too.
    """
    log = TraceLog(text=trace)
    engine.add_observer(log)
    cov = _coverage.active()
    if cov is not None:
        cov.add_program(ir.Program(plans=tuple(engine.plans)))
        engine.add_observer(cov)
    return Run(engine, log)
