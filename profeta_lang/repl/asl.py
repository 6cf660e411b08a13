"""``profeta repl agent.asl`` / ``project.mas2j``: the REPL on Jason agents, :class:`AslSession`.

The same prompt, table of commands and error rendering as the ``.pfa``
session (:class:`~profeta_lang.repl.base.BaseSession`); lines in Jason's
terms, read with :func:`profeta_lang.asl.parse_term`:

* ``+b(1)`` adds a belief (``source(self)`` unless it names a source), its
  ``+b`` event queued; ``-b(1)`` removes the first belief that unifies,
  ``-+b(2)`` replaces one; ``!g(1)`` (or ``g(1)``) posts a goal;
* ``?b(X) & X > 1`` lists every solution, as a plan's context finds them;
  ``.my_name(N)`` runs an internal action at once and shows its bindings;
* ``agents`` / ``agent NAME`` list the agents of a system and pick the one
  the lines talk to;
* ``trace on|off``: the per-cycle trace (:mod:`profeta_lang.engine.asl.trace`)
  while running; ``step`` always shows it, as the ``.pfa`` session's does.

The commands that show and run the system are in :mod:`.asl_show`.
"""

from __future__ import annotations

import contextlib
import difflib
import re
from pathlib import Path
from typing import Any, Callable, Iterator

from ..core.errors import ProfetaSyntaxError, Severity
from ..core.report import register_source, render
from .asl_show import AslShow
from .base import BaseSession
from .line import SOURCE, WORD, LineError

__all__ = ["AslSession", "ASL_COMMANDS", "is_asl"]

ASL_COMMANDS: dict[str, tuple[str, str]] = {
    "+b(...)": ("", "add a belief (with source(self)); its +b event is queued"),
    "-b(...)": ("", "remove the first belief that unifies (-+b(...) replaces one)"),
    "!g(...)": ("", "post a goal (or just type g(...))"),
    "?query": ("", "every solution of a query: ?b(X) & X > 1"),
    ".ia(...)": ("", "run an internal action now and show its bindings: .my_name(N)"),
    "kb": ("[PATTERN]", "the belief base and the rules, as Jason writes them; a pattern filters"),
    "plans": ("[NAME]", "the plan library (of trigger NAME), as Jason prints plans"),
    "intentions": ("", "the intentions, each stack top first, with the steps left"),
    "events": ("", "the event queue, oldest first (and the mailbox)"),
    "agents": ("", "the agents of the system, * on the one the lines talk to"),
    "agent": ("NAME", "talk to another agent"),
    "step": ("[N|Ss]", "run N reasoning cycles of every agent (default 1), or S seconds (step 5s, as advance)"),
    "run": ("[N]", "run until nothing is left to do or wait for, .stopMAS, or N cycles (10000)"),
    "advance": ("SECONDS", "let virtual time pass, running what falls due"),
    "time": ("", "the clock and the cycle count"),
    "trace": ("on|off", "show every cycle's decisions while running (step always shows them)"),
    "load": ("FILE", "load another .asl or .mas2j (a fresh system); a .pfa file: a .pfa session"),
    "reload": ("", "load the files again (a fresh system)"),
    "help": ("", "this list"),
    "quit": ("", "leave (or Ctrl-D)"),
}

_SYNONYMS = {
    "beliefs": "kb", "belief": "kb", "bb": "kb", "facts": "kb", "mind": "kb",
    "goals": "events", "queue": "events", "mailbox": "events", "stack": "intentions", "intents": "intentions",
    "go": "run", "continue": "run", "next": "step", "cycle": "step", "wait": "advance", "sleep": "advance",
    "clock": "time", "now": "time", "switch": "agent", "open": "load",
}

_SUFFIXES = (".asl", ".mas2j")


def is_asl(path: str | None) -> bool:
    """True for the files an :class:`AslSession` loads."""
    return path is not None and Path(path).suffix in _SUFFIXES


class AslSession(AslShow, BaseSession):
    """A REPL session on a system of Jason agents (one ``.asl`` agent, or a ``.mas2j`` project).

    Args:
        write: where output goes (one string, no trailing newline, per call).
        virtual: a virtual clock unless False (``--real-time``): stepping never waits.
        rich_tables: draw tables with rich (a terminal); plain text otherwise.
        seed: the seed of the agents' random numbers (``.random``, ``math.random``).
    """

    COMMANDS = ASL_COMMANDS
    SYNONYMS = _SYNONYMS
    SIGNS = "+-!?."
    GOAL_HINT = "to post the goal, write !{name} or !{name}(...)"
    BELIEF_HINT = "to add the belief, write +{name}(...); to see it, kb {name} or ?{name}(...)"
    VALUES_HELP = "terms are AgentSpeak's: 1, 2.5, \"text\", atom, [1, 2], f(X)[a]; X and _ are variables"

    def __init__(self, write: Callable[[str], None], *, virtual: bool | None = None, rich_tables: bool = False,
                 seed: int | None = None):
        self.write = write
        self.virtual = virtual is not False
        self.rich_tables = rich_tables
        self.seed = seed
        self.path: str | None = None
        self.system: Any = None
        self.current: str | None = None
        self.cycle = 0
        self._line = ""
        self.trace_on = False
        self._tracer: Any = None  # the system's AslTracer writing here, while one is attached
        self.switch: Callable[[str, int], bool] | None = None  # a .pfa file loaded: its own session (terminal.py)

    # ------------------------------------------------------------ loading

    def load(self, path: str, column: int = 1) -> bool:
        """Load the ``.asl`` agent or ``.mas2j`` project at ``path`` into a fresh system; on errors keep the old one."""
        from ..asl import load_system

        if not Path(path).is_file():
            raise LineError(f"no such file: {path}", column, column + len(path))
        if not is_asl(path):
            if self.switch is not None:
                return self.switch(path, column)
            raise LineError(f"{path} is not an .asl agent or a .mas2j project", column, column + len(path),
                            "a .pfa program has a session of its own: profeta repl FILE.pfa")
        try:
            system, diagnostics = load_system([(None, path)], virtual=self.virtual, seed=self.seed, out=self.write)
        except Exception as exc:  # an environment's __init__ that raises, ...: said, the old system kept
            self.write(f"{path}: loading failed: {type(exc).__name__}: {exc}")
            return False
        errors = [d for d in diagnostics if d.severity is Severity.ERROR]
        for d in errors:
            self.write(render(d))
        if system is None:
            self.write(f"{path} not loaded: {len(errors)} error{'s' if len(errors) != 1 else ''}"
                       + ("; the previous system is still loaded" if self.system is not None else ""))
            return False
        self._stop_environment()
        self.system, self.path, self.cycle = system, path, 0
        self._tracer = None
        if self.trace_on:
            self._trace(True)
        names = system.agent_names()
        self.current = names[0] if names else None
        queued = sum(len(a.events) for a in system.agents.values())
        plans = sum(len(a.plans) for a in system.agents.values())
        tail = f"; {queued} event{'s' if queued != 1 else ''} queued (step or run)" if queued else ""
        if len(names) == 1:
            self.write(f"loaded {path}: agent {names[0]}, {plans} plan{'s' if plans != 1 else ''}{tail}")
        else:
            self.write(f"loaded {path}: {len(names)} agents ({', '.join(names)}), {plans} plans{tail}; "
                       f"talking to {self.current}")
        return True

    def _stop_environment(self) -> None:
        env = self.system.environment if self.system is not None else None
        if env is not None:
            try:
                env.stop()
            except Exception as exc:  # the user's environment: said, the session goes on
                self.write(f"the environment's stop() raised {type(exc).__name__}: {exc}")

    def close(self) -> None:
        """The environment's ``stop()``, as at the end of a run."""
        self._stop_environment()

    def interrupted(self) -> None:
        """Ctrl-C at the prompt: nothing runs in the background, so nothing to pause."""

    def start_recording(self, path: str) -> None:
        """``--record`` is the ``.pfa`` engine's; an ``.asl`` session does not record."""
        raise OSError("--record works with .pfa programs only")

    # ------------------------------------------------------------ trace

    def _trace(self, on: bool) -> None:
        """Attach (on) or take off this session's tracer: the per-cycle records of engine/asl/trace.py, as text."""
        from ..engine.asl.trace import AslTracer, observe, unobserve
        from ..views.asl_trace import AslTextTrace

        if self.system is None:
            return
        if on and self._tracer is None:
            self._tracer = AslTracer([AslTextTrace(self.write)])  # one a system: its intentions keep their numbers
        if on and self._tracer not in _observers(self.system):
            observe(self.system, self._tracer)
        elif not on and self._tracer is not None:
            unobserve(self.system, self._tracer)

    def cmd_trace(self, arg: str, col: int) -> None:
        if arg not in ("on", "off"):
            raise LineError("expected on or off: trace on|off", col, col + max(1, len(arg)))
        self.trace_on = arg == "on"
        self._trace(self.trace_on)
        self.write(f"trace {arg}")

    @contextlib.contextmanager
    def _traced(self) -> Iterator[None]:
        """What ``step`` runs is traced, as the .pfa session's ``step`` shows what happened, with trace off too."""
        self._trace(True)
        try:
            yield
        finally:
            if not self.trace_on:
                self._trace(False)

    # ------------------------------------------------------------ the agent the lines talk to

    @property
    def agent(self) -> Any:
        """The agent the lines talk to (a LineError when nothing is loaded)."""
        if self.system is None or self.current not in self.system.agents:
            if self.system is not None and self.system.agents:
                self.current = next(iter(self.system.agents))
                return self.system.agents[self.current]
            raise LineError("no agent: load FILE.asl first", 1, None,
                            "profeta repl agent.asl, or load agent.asl here")
        return self.system.agents[self.current]

    def prompt_text(self) -> str:
        if self.system is not None and len(self.system.agents) > 1:
            return f"profeta[{self.current}]> "
        return "profeta> "

    def cmd_agents(self, arg: str, col: int) -> None:
        self._no_arg("agents", arg, col)
        if self.system is None or not self.system.agents:
            self.write("no agents")
            return
        rows = []
        for name, a in self.system.agents.items():
            rows.append(["*" if name == self.current else "", name, str(len(a.bb)), str(len(a.plans)),
                         str(len(a.intentions())), str(len(a.events)), str(len(a.mailbox))])
        self.table(["", "agent", "beliefs", "plans", "intentions", "events", "messages"], rows)

    def cmd_agent(self, arg: str, col: int) -> None:
        if not arg:
            self.write(f"talking to {self.agent.name}")
            return
        m = WORD.match(arg)
        if m is None or m.end() != len(arg):
            raise LineError("expected an agent's name: agent NAME", col, col + len(arg))
        names = self.system.agent_names() if self.system is not None else []
        if arg not in names:
            close = difflib.get_close_matches(arg, names, 1)
            raise LineError(f"no agent named `{arg}`", col, col + len(arg),
                            f"did you mean `{close[0]}`?" if close else "agents: " + (", ".join(names) or "none"))
        self.current = arg
        self.write(f"talking to {arg}")

    # ------------------------------------------------------------ names

    def _names(self, kind: str) -> dict[str, set[int]]:
        out: dict[str, set[int]] = {}
        if self.system is None:
            return out
        for a in self.system.agents.values():
            for plan in a.plans:
                lit = plan.trigger.literal
                if plan.trigger.kind == kind and hasattr(lit, "functor"):
                    out.setdefault(lit.functor, set()).add(len(lit.args))
            if kind == "belief":
                for b in a.bb:
                    out.setdefault(b.functor, set()).add(len(b.args))
        return out

    def goal_names(self) -> dict[str, set[int]]:
        """Goal name -> the arities some plan achieves it with."""
        return self._names("achieve")

    def belief_names(self) -> dict[str, set[int]]:
        """Belief name -> arities: those believed, and the triggers of belief plans."""
        return self._names("belief")

    def completions(self) -> list[str]:
        """Commands, agents, goals, beliefs, internal actions."""
        words = {c for c in self.COMMANDS if c[0].isalpha()}
        words.update(self.goal_names())
        words.update(self.belief_names())
        if self.system is not None:
            words.update(self.system.agent_names())
            words.update(self.system.stdlib)
            words.update(self.system.agent_actions)
            words.update(self.system.context_actions)
        return sorted(words)

    # ------------------------------------------------------------ reading a term of the line

    def execute(self, line: str) -> bool:
        self._line = line.rstrip("\r\n")
        return super().execute(line)

    def _term(self, text: str, col: int) -> Any:
        """The term ``text`` holds; ``col`` is where it starts on the line (for the caret)."""
        from ..asl import parse_term

        if not text.strip():
            raise LineError("expected a literal after the sign", col, None)
        try:
            return parse_term(" " * (col - 1) + text, SOURCE)  # padded: the columns are the line's
        except ProfetaSyntaxError as exc:
            raise LineError.at(exc.message, exc.span, exc.hint) from None
        finally:
            register_source(SOURCE, self._line + "\n")  # the caret under the line as typed

    def _literal(self, text: str, col: int, what: str, *, ground: bool = False) -> Any:
        from ..engine.asl.terms import Struct, variables

        t = self._term(text, col)
        if type(t) is not Struct or t.functor.startswith("."):
            raise LineError(f"{what} is a literal, like b(1) or ~b(a)[x]", col, col + len(text.rstrip()))
        if ground:
            for v in variables(t):
                at = _column_of(v.name, text, col)
                raise LineError(f"the variable {v.name}: {what} takes values only", at, at + len(v.name),
                                "write a value, like 1, a or \"a\"; variables are for queries (?b(X), kb b(X))")
        return t

    # ------------------------------------------------------------ + - ! ? .

    def _signed(self, sign: str, text: str, col: int) -> None:
        from ..engine.asl.intentions import SRC_SELF, fresh, with_source
        from ..engine.asl.terms import to_text

        agent = self.agent
        if sign == "?":
            self.query(text[1:], col + 1)
            return
        if sign == ".":
            self.internal(text, col)
            return
        if sign == "!":
            skip = 2 if text.startswith("!!") else 1
            lit = self._literal(text[skip:], col + skip, "a goal")
            if not agent.has_relevant("+", "achieve", lit):
                goals = self.goal_names()
                close = difflib.get_close_matches(lit.functor, list(goals), 1)
                hint = (f"did you mean `{close[0]}`?" if close else
                        f"`{lit.functor}` is a belief: +{lit.functor}(...) adds it, ?{lit.functor}(...) asks"
                        if lit.functor in self.belief_names() else "no plan of this agent achieves it")
                raise LineError(f"{agent.name} has no plan for +!{lit.functor}/{len(lit.args)}", col + skip,
                                col + skip + len(lit.functor), hint)
            goal = with_source(fresh(lit), SRC_SELF)
            agent.post_goal(goal)
            self.write(f"queued +!{to_text(goal)} (step or run)")
            return
        if text.startswith("-+"):
            lit = self._literal(text[2:], col + 2, "a belief replaced", ground=True)
            self._remove(agent, _any_args(lit), quiet=True)
            self._add(agent, lit)
            return
        if sign == "+":
            self._add(agent, self._literal(text[1:], col + 1, "a belief added", ground=True))
            return
        self._remove(agent, self._literal(text[1:], col + 1, "a belief removed"), col=col + 1)

    def _add(self, agent: Any, lit: Any) -> None:
        from ..engine.asl.intentions import SRC_SELF, with_source
        from ..engine.asl.terms import to_text

        lit = with_source(lit, SRC_SELF)
        before = len(agent.events)
        if not agent.add_belief(lit, None):
            self.write(f"{to_text(lit)} is believed already")
            return
        reacts = "its event is queued" if len(agent.events) > before else "no plan reacts to it"
        self.write(f"added {to_text(lit)}; {reacts}")

    def _remove(self, agent: Any, pattern: Any, *, quiet: bool = False, col: int = 1) -> None:
        from ..engine.asl.terms import resolve, to_text

        from ..engine.asl.unify import unify

        # What del_belief takes: the first belief that unifies (shown with all its annotations).
        match = next((b for b in agent.bb.candidates(pattern.key) if unify(pattern, b, {}) is not None), None)
        before = len(agent.events)
        env = agent.del_belief(pattern, {}, None) if match is not None else None
        if env is None:
            if not quiet:
                raise LineError(f"{agent.name} believes nothing that unifies with {to_text(pattern)}", col,
                                col + len(pattern.functor), f"kb {pattern.functor} lists what it believes")
            return
        reacts = "its event is queued" if len(agent.events) > before else "no plan reacts to it"
        gone = resolve(pattern, env)
        self.write(f"removed {to_text(match if not gone.annots else gone)}; {reacts}")


def _observers(system: Any) -> list:
    """The observers on ``system``: none, its tracer, or those its fan-out calls."""
    from ..engine.asl.trace import AslObservers

    now = system.tracer
    return [] if now is None else list(now.observers) if isinstance(now, AslObservers) else [now]


def _any_args(lit: Any) -> Any:
    """``b(_, _)[source(self)]``: what ``-+b(...)`` removes first."""
    from ..engine.asl.intentions import SRC_SELF
    from ..engine.asl.terms import Struct, Var

    return Struct(lit.functor, tuple(Var("_") for _ in lit.args), (SRC_SELF,), lit.neg)


def _column_of(name: str, text: str, col: int) -> int:
    """The column of the variable ``name`` in ``text`` (which starts at ``col``)."""
    m = re.search(r"(?<![A-Za-z0-9_\"])" + re.escape(name) + r"(?![A-Za-z0-9_])", text)
    return col + (m.start() if m else 0)
