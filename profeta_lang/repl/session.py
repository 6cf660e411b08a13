"""``profeta repl``: explore a running program from a prompt.

A :class:`Session` holds one engine (and the program it was loaded from) and
executes command lines: ``+b(...)``, ``-b(...)``, ``!g(...)``, ``kb``,
``plans``, ``step``, ``run``/``pause``, ... (``help`` lists them; see
``docs/repl.md``). It writes everything through one function, so the same
session serves a terminal (prompt_toolkit: history, completion; rich
tables) and piped input (plain text, each command echoed after ``> ``),
which is how tests drive it.

A bad line never ends the session: it gets ``<repl>:1:col: error: ...``,
the line, a caret, and the engine is untouched.
"""

from __future__ import annotations

import difflib
import re
import sys
import threading
import time
from pathlib import Path
from typing import Any, Callable, Iterable

from ..core import ir
from ..core.clock import RealClock, VirtualClock
from ..core.errors import Diagnostic, Severity
from ..core.ir import BeliefKind, DeclKind, TriggerKind
from ..core.report import register_source, render
from ..core.terms import Var, format_term
from ..launch.build import build_engine, uses_virtual_time
from ..views.trace import TextTrace, plan_text, step_text, where

__all__ = ["Session", "PacedClock", "main", "COMMANDS"]

SOURCE = "<repl>"

#: command -> (argument synopsis, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "+b(...)": ("", "assert a belief (an undeclared name becomes a plain belief)"),
    "-b(...)": ("", "retract a belief"),
    "!g(...)": ("", "achieve a goal (or just type g(...))"),
    "kb": ("[PATTERN]", "the beliefs; a pattern with variables (\"X\", _) filters"),
    "plans": ("[NAME]", "the plans (of trigger NAME) with their source positions"),
    "stage": ("", "the current stage"),
    "stages": ("", "every stage"),
    "intentions": ("", "the intention stack, top first, with each intention's remaining steps"),
    "events": ("", "the event queue, oldest first"),
    "step": ("[N]", "run N cycles (default 1) and show what happened"),
    "run": ("", "run in the background (the prompt stays usable)"),
    "pause": ("", "stop a background run"),
    "wait": ("[SECONDS]", "wait until a background run halts or has nothing left to do (at most SECONDS, 10)"),
    "trace": ("on|off", "show every cycle's decisions while running"),
    "load": ("FILE", "load another program (a fresh engine)"),
    "reload": ("", "load the program again from its file (a fresh engine)"),
    "help": ("", "this list"),
    "quit": ("", "leave (or Ctrl-D)"),
}

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

# Words a user of another BDI tool or shell types for a command that has another name here.
_SYNONYMS = {
    "beliefs": "kb", "belief": "kb", "facts": "kb", "bb": "kb", "ls": "kb",
    "goals": "events", "queue": "events", "stack": "intentions", "intents": "intentions",
    "go": "run", "continue": "run", "stop": "pause", "next": "step", "cycle": "step", "open": "load",
}


class PacedClock(VirtualClock):
    """A virtual clock that, while :attr:`pacing`, lets time pass at wall-clock speed.

    A background ``run`` on a virtual clock would otherwise race virtual
    time ahead (each idle poll jumps a polling period at once). Stepping is
    never paced.
    """

    def __init__(self) -> None:
        super().__init__()
        self.pacing = False
        self.cancel = threading.Event()

    def sleep(self, seconds: float) -> None:
        if self.pacing and seconds > 0:
            self.cancel.wait(seconds)
        super().sleep(seconds)

    def wait(self, wake: threading.Event, timeout: float | None) -> bool:
        if not self.pacing:
            return super().wait(wake, timeout)
        if wake.is_set():
            return True
        if timeout is None:
            return wake.wait()
        start = time.monotonic()
        woken = wake.wait(timeout)
        VirtualClock.sleep(self, min(timeout, time.monotonic() - start) if woken else timeout)
        return woken


class _LineError(Exception):
    """A bad command line: its diagnostic is shown, nothing was done."""

    def __init__(self, message: str, column: int = 1, end_column: int | None = None, hint: str | None = None):
        super().__init__(message)
        self.diagnostic = Diagnostic(
            Severity.ERROR, message, ir.Span(SOURCE, 1, column, 1 if end_column else None, end_column), hint
        )

    @classmethod
    def at(cls, message: str, span: ir.Span | None, hint: str | None = None) -> "_LineError":
        if span is None:
            return cls(message, 1, None, hint)
        return cls(message, span.column, span.end_column, hint)


class Session:
    """One REPL session: a program, its engine, and the commands that act on them.

    Args:
        write: where output goes (one string, no trailing newline, per call).
        virtual: force a virtual (True) or real (False) clock; None: the program's option.
        rich_tables: draw tables with rich (a terminal); plain text otherwise.
        record: record the engine's external input to this file.
    """

    def __init__(
        self,
        write: Callable[[str], None],
        *,
        virtual: bool | None = None,
        rich_tables: bool = False,
        record: str | None = None,
    ):
        self.write = write
        self.virtual = virtual
        self.rich_tables = rich_tables
        self.path: str | None = None
        self.compiled: Any = None
        self.engine: Any = None
        self.declared: dict[str, int] = {}  # beliefs declared at the prompt -> arity
        self.trace_on = False
        self._trace: TextTrace | None = None
        self._thread: threading.Thread | None = None
        self._record_path: str | None = None
        self._recorder: Any = None
        self._record_file: Any = None
        self._new_engine(None)
        if record:
            self.start_recording(record)

    # ------------------------------------------------------------ program and engine

    def _make_clock(self, program: ir.Program | None):
        virtual = uses_virtual_time(program, self.virtual, default=program is None)
        return PacedClock() if virtual else RealClock()

    def _new_engine(self, program: ir.Program | None) -> None:
        trace = TextTrace(self.write, diagnostics=False) if self.trace_on else None
        # The program's options as `profeta run` applies them; load may raise: the session keeps its engine.
        engine = build_engine(program, clock=self._make_clock(program), reporter=self._report,
                              observers=(trace,) if trace is not None else ())
        if self._recorder is not None:
            self._close_recording("a recording covers one engine; this one starts afresh")
        if self.engine is not None:
            self.engine.shutdown()  # the engine replaced: its stop() hooks run (R20)
        self._trace = trace
        self.engine = engine  # build_engine made it PROFETA's engine too (for PROFETA.assert_belief in actions)
        self.declared = {}

    def start_recording(self, path: str) -> None:
        """Record the current engine's external input to ``path`` (for ``profeta run --replay``)."""
        from ..replay import Recorder, source_digest

        self._record_path = path
        if path.endswith(".gz"):
            import gzip

            self._record_file = gzip.open(path, "wt", encoding="utf-8")
        else:
            self._record_file = open(path, "w", encoding="utf-8")
        clock = "virtual" if self.engine.clock.virtual else "real"
        self._recorder = Recorder(self._record_file, self.engine, program=self.path, clock=clock,
                                  source_sha1=source_digest(self.path))
        self.engine.add_observer(self._recorder)

    def _close_recording(self, note: str | None = None) -> None:
        if self._recorder is not None:
            self._recorder.close()
            self._record_file.close()
            self._recorder = None
            if note:
                self.write(f"recording {self._record_path} closed: {note}")

    def load(self, path: str, column: int = 1) -> bool:
        """Compile and load ``path`` into a fresh engine; on errors keep what was loaded."""
        from ..pfa import compile_file

        self._pause(quiet=True)
        if not Path(path).is_file():
            raise _LineError(f"no such file: {path}", column, column + len(path))
        if self.path is not None:
            # A fresh start: the program's own Python modules (a simulated world...) are imported anew.
            _forget_modules_under(Path(path).resolve().parent)
            _forget_modules_under(Path(self.path).resolve().parent)
        result = compile_file(path)
        for d in result.diagnostics:
            if d.severity is Severity.ERROR:
                self.write(render(d))
        if result.program is None:
            errors = sum(1 for d in result.diagnostics if d.severity is Severity.ERROR)
            self.write(f"{path} not loaded: {errors} error{'s' if errors != 1 else ''}"
                       + ("; the previous program is still loaded" if self.path else ""))
            return False
        old_path, old_compiled = self.path, self.compiled
        self.path, self.compiled = path, result
        try:
            self._new_engine(result.program)
        except Exception as exc:
            self.path, self.compiled = old_path, old_compiled
            self.write(f"{path}: loading the program failed: {type(exc).__name__}: {exc}")
            return False
        program = result.program
        n = len(program.plans)
        stages = len(program.stages)
        queued = sum(1 for item in program.setup if isinstance(item, (ir.InitialBelief, ir.InitialGoal)))
        tail = f"; {queued} start-up input{'s' if queued != 1 else ''} queued (step or run)" if queued else ""
        self.write(f"loaded {path}: {n} plan{'s' if n != 1 else ''}, {stages} stage{'s' if stages != 1 else ''}{tail}")
        return True

    def close(self) -> None:
        """Stop a background run, shut the engine down (its stop() hooks, R20) and close the recording."""
        self._pause(quiet=True)
        self.engine.shutdown()
        self._close_recording()

    def interrupted(self) -> None:
        """Ctrl-C at the prompt: a background run is paused (and the prompt comes back)."""
        if self.running:
            self._pause()

    # ------------------------------------------------------------ names

    def _entities(self) -> dict:
        return dict(self.compiled.entities) if self.compiled is not None else {}

    def _arities(self, kinds: Iterable[TriggerKind], with_body: bool) -> dict[str, set[int]]:
        out: dict[str, set[int]] = {}
        kinds = tuple(kinds)
        for plan in self.engine.plans:
            t = plan.trigger
            if t.kind in kinds:
                out.setdefault(t.atom.name, set()).add(t.atom.arity)
            if with_body:
                for c in plan.context:
                    if isinstance(c, ir.BeliefQuery):
                        out.setdefault(c.atom.name, set()).add(c.atom.arity)
                for s in plan.body:
                    if isinstance(s, (ir.AddBelief, ir.DelBelief)):
                        out.setdefault(s.atom.name, set()).add(s.atom.arity)
        return out

    def belief_names(self) -> dict[str, set[int]]:
        """Belief name -> arities it is known with (empty: any)."""
        out = self._arities((TriggerKind.ADD, TriggerKind.DEL), with_body=True)
        for name, ent in self._entities().items():
            if ent.is_belief:
                out.setdefault(name, set())
                if ent.arity is not None:
                    out[name] = {ent.arity}
        for fact in list(self.engine.kb):
            out.setdefault(fact.name, set()).add(fact.arity)
        for name, arity in self.declared.items():
            out.setdefault(name, set()).add(arity)
        out.setdefault("start", {0})
        return out

    def goal_names(self) -> dict[str, set[int]]:
        """Goal name -> arities it has plans (or a declaration) for."""
        out = self._arities((TriggerKind.ACHIEVE,), with_body=False)
        for name, ent in self._entities().items():
            if ent.kind is DeclKind.GOAL:
                out.setdefault(name, set())
                if ent.arity is not None:
                    out[name].add(ent.arity)
        return out

    def action_names(self) -> set[str]:
        names = {n for n, e in self._entities().items() if e.kind is DeclKind.ACTION}
        for plan in self.engine.plans:
            for s in plan.body:
                if isinstance(s, ir.ActionCall):
                    names.add(s.atom.name)
        return names

    def completions(self) -> list[str]:
        """Every word worth completing: commands, beliefs, goals, actions, stages."""
        words = {c for c in COMMANDS if c[0].isalpha()}
        words.update(self.belief_names())
        words.update(self.goal_names())
        words.update(self.action_names())
        words.update(self.engine.stages())
        return sorted(words)

    def _constants(self) -> dict:
        return dict(getattr(self.compiled, "constants", None) or {})

    # ------------------------------------------------------------ output

    def _report(self, diag: Diagnostic) -> None:
        if diag.handled and not self.trace_on:  # a failure a -g plan took over: shown with `trace on`
            return
        self.write(render(diag))

    def table(self, headers: list[str], rows: list[list[str]]) -> None:
        if not rows:
            return
        if self.rich_tables:
            from rich.console import Console
            from rich.table import Table

            t = Table(*headers, show_edge=False, header_style="bold")
            for r in rows:
                t.add_row(*r)
            console = Console(force_terminal=True, width=max(80, _term_width()), highlight=False)
            with console.capture() as cap:
                console.print(t, end="")
            self.write(cap.get().rstrip("\n"))
            return
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]
        fmt = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()  # noqa: E731
        self.write(fmt(headers))
        for r in rows:
            self.write(fmt(r))

    # ------------------------------------------------------------ executing lines

    def execute(self, line: str) -> bool:
        """Run one command line; False when the session should end."""
        text = line.rstrip("\r\n")
        if not text.strip() or text.lstrip().startswith("#"):
            return True
        register_source(SOURCE, text + "\n")
        try:
            return self._dispatch(text)
        except KeyboardInterrupt:
            self.write("interrupted")
        except _LineError as exc:
            self.write(render(exc.diagnostic))
        except Exception as exc:  # never a traceback, never the end of the session
            self.write(f"error: {type(exc).__name__}: {exc}")
        return True

    def _dispatch(self, text: str) -> bool:
        stripped = text.lstrip()
        col = len(text) - len(stripped) + 1
        first = stripped[0]
        if first in "+-!":
            self._attitude(first, stripped[1:], col + 1)
            return True
        m = _WORD.match(stripped)
        if m is None:
            raise _LineError(f"a command starts with a name, +, - or !, not `{first}`", col, col + 1,
                             "`help` lists the commands")
        word = m.group(0)
        rest = stripped[m.end():]
        if rest.lstrip().startswith("(") and word not in ("kb", "plans"):
            self._attitude("!", stripped, col)
            return True
        arg = rest.strip()
        arg_col = col + m.end() + (len(rest) - len(rest.lstrip()))
        handler = getattr(self, f"cmd_{word}", None)
        if handler is None or word.startswith("_"):
            close = ([_SYNONYMS[word]] if word in _SYNONYMS
                     else difflib.get_close_matches(word, [c for c in COMMANDS if c[0].isalpha()], 1))
            hint = f"did you mean `{close[0]}`?" if close else "`help` lists the commands"
            if word in self.goal_names():
                hint = f"to achieve the goal, write {word}(...)"
            elif word in self.belief_names():
                hint = f"to assert the belief, write +{word}(...); to see it, kb {word}(...)"
            raise _LineError(f"unknown command `{word}`", col, col + len(word), hint)
        result = handler(arg, arg_col)
        return result is not False

    # ------------------------------------------------------------ + - !

    def _parse(self, text: str, column: int) -> tuple:
        from ..pfa.syntax.line import parse_atom

        parsed, diags = parse_atom(text, SOURCE, 1, column, self._constants())
        if diags:
            d = diags[0]
            raise _LineError.at(d.message, d.span, d.hint)
        return parsed

    def _require_ground(self, what: str, args: tuple, spans: tuple) -> None:
        for i, a in enumerate(args):
            if type(a) is Var:
                name = "`_`" if a.name == "_" else f'the variable "{a.name}"'
                raise _LineError.at(f"argument {i + 1} is {name}: {what} takes values only", spans[i],
                                    'write a value, like 1 or "a"; variables are for patterns (kb, plans)')

    def _check_arity(self, name: str, n: int, known: set[int], role: str, span: ir.Span | None) -> None:
        if known and n not in known:
            want = " or ".join(str(k) for k in sorted(known))
            raise _LineError.at(f"`{name}` takes {want} argument{'s' if want != '1' else ''}, but {n} "
                                f"{'is' if n == 1 else 'are'} given here", span, f"the {role} as the program uses it")

    def _attitude(self, sign: str, text: str, column: int) -> None:
        name, args, name_span, spans = self._parse(text, column)
        beliefs = self.belief_names()
        goals = self.goal_names()
        actions = self.action_names()
        if sign == "!":
            if name not in goals:
                what = "a belief" if name in beliefs else "an action" if name in actions else None
                hint = f"`{name}` is {what}" + (f"; assert it with +{name}(...)" if what == "a belief" else "") if what else None
                if hint is None:
                    close = difflib.get_close_matches(name, list(goals), 1)
                    hint = f"did you mean `{close[0]}`?" if close else "no plan achieves it"
                raise _LineError.at(f"unknown goal `{name}`", name_span, hint)
            self._check_arity(name, len(args), goals[name], "goal", name_span)
            self._require_ground("a goal to achieve", args, spans)
            # Said before it is queued: a background run may take it, and print, at once.
            self.write(f"queued {name}({_args(args)}){self._when()}")
            self.engine.achieve(ir.Atom(name, args))
            return
        if name in goals or name in actions:
            raise _LineError.at(f"`{name}` is {'a goal' if name in goals else 'an action'}, not a belief", name_span,
                                f"achieve a goal with !{name}(...)" if name in goals else None)
        self._require_ground("a belief asserted or retracted", args, spans)
        atom = ir.Atom(name, args)
        if name not in beliefs:
            if sign == "-":
                raise _LineError.at(f"unknown belief `{name}`: there is nothing to retract", name_span)
            self.declared[name] = len(args)
            self.write(f"note: `{name}` is not declared: declared as a plain belief {name}/{len(args)}")
            self.write(f"queued {sign}{atom}{self._when()}")
            self.engine.assert_belief(atom, kind=BeliefKind.BELIEF)
            return
        self._check_arity(name, len(args), beliefs[name], "belief", name_span)
        # Said before it is queued: a background run may take it, and print, at once.
        self.write(f"queued {sign}{atom}{self._when()}")
        if sign == "+":
            self.engine.assert_belief(atom)
        else:
            self.engine.retract_belief(atom)

    def _when(self) -> str:
        return "" if self.running else " (applied at the next cycle: step or run)"

    # ------------------------------------------------------------ inspection

    def cmd_kb(self, arg: str, col: int) -> None:
        pattern = None
        if arg:
            name, args, _, _ = self._parse(arg, col)
            pattern = ir.Atom(name, args)
        for _ in range(20):  # a background run may change the KB while we read it
            try:
                facts = list(self.engine.kb) if pattern is None else self.engine.kb.query(pattern)
                break
            except RuntimeError:
                time.sleep(0.001)
        else:
            raise _LineError("the KB kept changing while being read: pause first")
        if not facts:
            self.write("no beliefs" + (" match" if arg else ""))
            return
        self.table(["belief", "kind"], [[str(f), f.kind.value] for f in facts])

    def cmd_plans(self, arg: str, col: int) -> None:
        name = arg
        if arg:
            m = _WORD.match(arg)
            if m is None or m.end() != len(arg.rstrip()):
                raise _LineError("expected a name: plans NAME", col, col + len(arg))
        sites = getattr(self.compiled, "plan_sites", None) or {}
        rows = []
        for i, plan in enumerate(self.engine.plans, 1):
            if name and plan.trigger.atom.name != name:
                continue
            at = where(plan.span) or "?"
            site = sites.get(id(plan))
            if site:  # made by a plan group: say which instance
                call, _, pos = site.partition(" at ")
                parts = pos.rsplit(":", 2)
                at += f" ({call.strip('`')} at line {parts[1]})" if len(parts) == 3 else f" ({site})"
            rows.append([str(i), at, plan.stage or "", str(plan)])
        if not rows:
            self.write(f"no plan for `{name}`" if name else "no plans")
            return
        self.table(["#", "where", "stage", "plan"], rows)

    def cmd_stage(self, arg: str, col: int) -> None:
        self._no_arg("stage", arg, col)
        stage = self.engine.stage
        self.write(f"stage {stage}" if stage is not None else "no stage yet")

    def cmd_stages(self, arg: str, col: int) -> None:
        self._no_arg("stages", arg, col)
        stages = self.engine.stages()
        if not stages:
            self.write("the program has no stages")
            return
        for s in stages:
            self.write(("* " if s == self.engine.stage else "  ") + s)

    def cmd_intentions(self, arg: str, col: int) -> None:
        self._no_arg("intentions", arg, col)
        stack = self.engine.intentions()
        if not stack:
            self.write("no intentions")
            return
        for depth, it in enumerate(reversed(stack)):
            plan = it.plan.plan
            bind = ", ".join(f"{k}={format_term(v)}" for k, v in it.bindings.items() if not k.startswith("_"))
            self.write(f"{depth}: {plan_text(plan)}  [{where(plan.span) or '?'}]" + (f"  {bind}" if bind else ""))
            rest = it.remaining()
            self.write("     next: " + (", ".join(step_text(s, it.bindings) for s in rest) if rest else "(nothing)"))

    def cmd_events(self, arg: str, col: int) -> None:
        self._no_arg("events", arg, col)
        events = self.engine.events()
        if not events:
            self.write("no events")
            return
        for i, e in enumerate(events):
            self.write(f"{i}: {e}")

    # ------------------------------------------------------------ running

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def cmd_step(self, arg: str, col: int) -> None:
        n = 1
        if arg:
            if not arg.isdigit() or int(arg) < 1:
                raise _LineError("expected a number of cycles: step N", col, col + len(arg))
            n = int(arg)
        if self.running:
            raise _LineError("the program is running in the background: pause first", 1, 5)
        if self.engine.halted:
            self.write("the program has halted; reload to start again")
            return
        trace = None
        if not self.trace_on:
            trace = TextTrace(self.write, diagnostics=False)
            self.engine.add_observer(trace)
        start = self.engine.cycle
        try:
            for _ in range(n):
                if self.engine.halted:
                    break
                self.engine.step()
        finally:
            if trace is not None:
                self.engine.remove_observer(trace)
        ran = self.engine.cycle - start
        summary = f"{ran} cycle{'s' if ran != 1 else ''} run; now cycle {self.engine.cycle}, t={self.engine.clock.now():.3f}"
        if self.engine.halted:
            summary += f"; halted (status {self.engine.exit_status})"
        self.write(summary)

    def cmd_run(self, arg: str, col: int) -> None:
        self._no_arg("run", arg, col)
        if self.running:
            self.write("already running")
            return
        if self.engine.halted:
            self.write("the program has halted; reload to start again")
            return
        engine = self.engine
        clock = engine.clock
        if isinstance(clock, PacedClock):
            clock.cancel.clear()
            clock.pacing = True

        def work() -> None:
            try:
                outcome = engine.run()
            except Exception as exc:
                self.write(f"error: the run stopped: {type(exc).__name__}: {exc}")
                return
            finally:
                if isinstance(clock, PacedClock):
                    clock.pacing = False
            if outcome.value != "stopped":
                self.write(f"run ended ({outcome.value}) at cycle {engine.cycle}")

        self.write("running in the background (pause to stop)")
        self._thread = threading.Thread(target=work, name="profeta-repl-run", daemon=True)
        self._thread.start()

    def cmd_pause(self, arg: str, col: int) -> None:
        self._no_arg("pause", arg, col)
        if not self.running:
            self.write("not running")
            return
        self._pause()

    def _pause(self, quiet: bool = False) -> None:
        thread = self._thread
        if thread is None or not thread.is_alive():
            return
        self.engine.stop()
        clock = self.engine.clock
        if isinstance(clock, PacedClock):
            clock.cancel.set()
        thread.join(timeout=5.0)
        self._thread = None
        if not quiet:
            self.write(f"paused at cycle {self.engine.cycle}, t={clock.now():.3f}")

    def cmd_wait(self, arg: str, col: int) -> None:
        timeout = 10.0
        if arg:
            try:
                timeout = float(arg)
            except ValueError:
                raise _LineError("expected seconds: wait SECONDS", col, col + len(arg)) from None
        if not self.running:
            self.write("not running")
            return
        if not self.settle(timeout, with_sensors=True):
            self.write("still running")

    def settle(self, timeout: float = 5.0, *, with_sensors: bool = False) -> bool:
        """Wait (at most ``timeout`` s) until a background run has halted or sits idle.

        Used before each piped line, so that a script's output does not
        depend on thread timing. A program with sensors is never idle, so
        unless ``with_sensors`` it is not waited for.
        """
        thread = self._thread
        if thread is None:
            return True
        engine = self.engine
        if engine.sensors and not with_sensors:
            return False
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not thread.is_alive():
                thread.join()
                self._thread = None
                return True
            if engine.idle() and not engine.sensors:
                cycle = engine.cycle
                time.sleep(0.02)
                if engine.idle() and engine.cycle == cycle:
                    return True
                continue
            time.sleep(0.005)
        return False

    def cmd_trace(self, arg: str, col: int) -> None:
        if arg not in ("on", "off"):
            raise _LineError("expected on or off: trace on|off", col, col + max(1, len(arg)))
        on = arg == "on"
        if on and self._trace is None:
            self._trace = TextTrace(self.write, diagnostics=False)
            self.engine.add_observer(self._trace)
        elif not on and self._trace is not None:
            self.engine.remove_observer(self._trace)
            self._trace = None
        self.trace_on = on
        self.write(f"trace {arg}")

    # ------------------------------------------------------------ session

    def cmd_load(self, arg: str, col: int) -> None:
        if not arg:
            raise _LineError("expected a file: load FILE", col)
        self.load(arg, col)

    def cmd_reload(self, arg: str, col: int) -> None:
        self._no_arg("reload", arg, col)
        if self.path is None:
            raise _LineError("nothing to reload: load FILE first", 1, 7)
        self.load(self.path)

    def cmd_help(self, arg: str, col: int) -> None:
        width = max(len(c) + len(a) + 1 for c, (a, _) in COMMANDS.items())
        for c, (a, text) in COMMANDS.items():
            self.write(f"  {(c + ' ' + a).strip():<{width}}  {text}")
        self.write("  values use the language's syntax: 1, 2.5, \"text\", (1, 2); \"X\" and _ are variables")

    def cmd_quit(self, arg: str, col: int) -> bool:
        return False

    cmd_exit = cmd_quit

    def _no_arg(self, cmd: str, arg: str, col: int) -> None:
        if arg:
            raise _LineError(f"`{cmd}` takes no argument", col, col + len(arg))


def _forget_modules_under(directory: Path) -> None:
    """Drop from ``sys.modules`` the modules defined in ``directory`` (not profeta_lang, not installed ones)."""
    import os

    base = str(directory) + os.sep
    ours = str(Path(__file__).resolve().parents[1]) + os.sep  # profeta_lang/
    installed = tuple(str(Path(p).resolve()) + os.sep for p in {sys.prefix, sys.base_prefix, sys.exec_prefix})
    for name, module in list(sys.modules.items()):
        f = getattr(module, "__file__", None)
        if not f:
            continue
        try:
            where = str(Path(f).resolve())
        except (OSError, ValueError):
            continue
        if where.startswith(base) and not where.startswith(ours) and not where.startswith(installed):
            del sys.modules[name]


def _args(args: tuple) -> str:
    return ", ".join(format_term(a) for a in args)


def _term_width() -> int:
    import shutil

    return shutil.get_terminal_size((100, 24)).columns


# ---------------------------------------------------------------- front ends


def run_piped(session: Session, lines: Iterable[str]) -> None:
    """Execute ``lines`` one by one, each echoed after ``> `` (scripts, tests)."""
    for line in lines:
        text = line.rstrip("\r\n")
        session.settle()
        session.write(f"> {text}")
        if not session.execute(text):
            break


def name_completer(session: Session) -> Any:
    """A prompt_toolkit completer of the session's commands and names (after ``+``, ``-``, ``!`` too)."""
    from prompt_toolkit.completion import Completer, Completion

    class _Names(Completer):
        def get_completions(self, document, complete_event):  # noqa: ANN001 - prompt_toolkit's API
            m = _WORD_BEFORE.search(document.text_before_cursor)
            word = m.group(0) if m else ""
            if not word:
                return
            for name in session.completions():
                if name.startswith(word) and name != word:
                    yield Completion(name, start_position=-len(word))

    return _Names()


def _interactive(session: Session) -> None:
    from prompt_toolkit import PromptSession
    from prompt_toolkit.history import FileHistory, InMemoryHistory
    from prompt_toolkit.patch_stdout import patch_stdout

    try:
        history: Any = FileHistory(str(Path.home() / ".profeta_history"))
    except Exception:
        history = InMemoryHistory()
    prompt = PromptSession(history=history, completer=name_completer(session), complete_while_typing=False)
    with patch_stdout(raw=True):
        while True:
            try:
                line = prompt.prompt("profeta> ")
            except KeyboardInterrupt:
                session.interrupted()
                continue
            except EOFError:
                break
            if not session.execute(line):
                break


_WORD_BEFORE = re.compile(r"[A-Za-z_][A-Za-z0-9_\-]*\Z")


def main(path: str | None = None, *, virtual: bool | None = None, record: str | None = None,
         stdin: Any = None, stdout: Any = None) -> int:
    """``profeta repl [FILE]``: interactive on a terminal, line by line when piped."""
    stdin = stdin or sys.stdin
    interactive = stdin.isatty() and (stdout or sys.stdout).isatty()
    lock = threading.Lock()

    def write(text: str) -> None:
        stream = stdout or sys.stdout  # looked up each time: prompt_toolkit's patch_stdout replaces it
        with lock:
            stream.write(text + "\n")
            stream.flush()

    session = Session(write, virtual=virtual, rich_tables=interactive)
    try:
        if path is not None:
            try:
                session.load(path)
            except _LineError as exc:
                write(f"profeta: {exc.diagnostic.message}")
        if record:
            try:
                session.start_recording(record)
            except OSError as exc:
                write(f"profeta: cannot write the recording {record}: {exc.strerror or exc}")
                return 2
        if interactive:
            write("profeta repl: `help` lists the commands, Ctrl-D leaves")
            _interactive(session)
        else:
            run_piped(session, stdin)
    except KeyboardInterrupt:
        pass
    finally:
        session.close()
    return 0
